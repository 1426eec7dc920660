# tests of growth
