# tests of toolkit/common
