# tests of mechanics
