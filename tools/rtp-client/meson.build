# rtp-client: the RTP/UDP client with retransmission (rtpbin's aux receiver),
# run by pipelines/client-udp.sh.  The glue library is shared with
# tools/rtp-server and tests/check/codec/test_balance_rtx.cpp.
rtp_client_glue = static_library('rtpclientglue', 'rtx_receive.cpp', 'receiver_pipeline.cpp',
  include_directories : top_inc, dependencies : [gst_dep])
rtp_client_glue_dep = declare_dependency(link_with : rtp_client_glue, include_directories : top_inc,
  dependencies : [gst_dep])
rtp_client_exe = executable('rtp-client', 'rtp_client.cpp',
  dependencies : [rtp_client_glue_dep], install : true)
