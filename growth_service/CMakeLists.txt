# growth_service: owned by its issue; see docs/architecture.md
