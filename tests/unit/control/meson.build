# owned by the unit/control work
