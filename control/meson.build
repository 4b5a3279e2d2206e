# Placeholder: the control work replaces this.
control_dep = declare_dependency(include_directories : top_inc, dependencies : [eigen_dep])
