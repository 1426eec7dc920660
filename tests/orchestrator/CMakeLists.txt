# tests of orchestrator
