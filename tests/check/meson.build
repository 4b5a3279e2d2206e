# GstCheck / GstHarness tests of the elements.
check_deps = [gstcheck_dep, gstbalance_common_dep, gstvideo_dep, gstrtp_dep]

subdir('codec')
