# tests: ipopt
