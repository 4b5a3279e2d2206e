# SPDX-License-Identifier: LGPL-2.1-or-later
# rtp-client: the RTP/UDP client with retransmission (rtpbin's aux receiver),
# run by pipelines/client-udp.sh; its glue is in tools/meson.build's rtp_glue.
rtp_client_exe = executable('rtp-client', 'rtp_client.cpp', dependencies : [rtp_glue_dep], install : true)
