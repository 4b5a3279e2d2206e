# owned by the check/codec work
