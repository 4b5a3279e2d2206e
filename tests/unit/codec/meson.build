# owned by the unit/codec work
