# owned by the unit/io work
