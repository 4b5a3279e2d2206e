# SPDX-License-Identifier: LGPL-2.1-or-later
# rtp-server: the server of pipelines/server-udp.sh and server-tcp.sh
# (balanceenc hooked to its rtpbin or tcpserversink, rtprtxsend as rtpbin's
# aux sender); its glue is in tools/meson.build's rtp_glue.
rtp_server_exe = executable('rtp-server', 'rtp_server.cpp', dependencies : [rtp_glue_dep], install : true)
