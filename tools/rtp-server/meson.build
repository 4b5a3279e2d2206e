# rtp-server: the server of pipelines/server-udp.sh and server-tcp.sh
# (balanceenc hooked to its rtpbin or tcpserversink, rtprtxsend as rtpbin's
# aux sender).  The RTCP tuning is shared with tools/rtp-client.
rtp_server_glue = static_library('rtpserverglue', 'rtx_send.cpp', 'sender_pipeline.cpp',
  include_directories : top_inc, dependencies : [rtp_client_glue_dep])
rtp_server_glue_dep = declare_dependency(link_with : rtp_server_glue, include_directories : top_inc,
  dependencies : [rtp_client_glue_dep])
rtp_server_exe = executable('rtp-server', 'rtp_server.cpp',
  dependencies : [rtp_server_glue_dep], install : true)
