# tests: qp
