# Placeholder: the volume I/O work replaces this.
volio_dep = declare_dependency(include_directories : top_inc, dependencies : [glm_dep])
