# TWCC settings of the twcc-*.sh scripts (sourced after common.sh, not run).
# A payloader adds the transport-wide sequence number header extension when its
# downstream caps carry an extmap for this URI; a receiving rtpbin whose caps
# carry it sends TWCC feedback, which the sending rtpbin turns into
# RTPTWCCPackets events upstream (to balanceenc).
TWCC_URI="http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01"
TWCC_EXTMAP="extmap-1=(string)\"$TWCC_URI\""
TWCC_RTP_CAPS="application/x-rtp,$TWCC_EXTMAP"
