# tests: multibody, SRBM
