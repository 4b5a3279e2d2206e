# Shared settings of the pipeline scripts (sourced, not run).
#   BUILD_DIR   meson build directory holding gst/libgstbalance.so (default: build)
#   SOURCE      the frame source (default: a live videotestsrc; e.g. SOURCE=volraysrc)
#   WIDTH HEIGHT FPS QUALITY KEY_INT_MAX   stream settings
#   OUT_DIR     where the client writes images when there is no display
#   PAYLOADER DEPAYLOADER   the RTP payload format's elements: rtpbalancepay /
#               rtpbalancedepay (default; a lost packet costs only its slices) or
#               rtpgstpay / rtpgstdepay (the caps in-band; a lost packet costs the frame)
#   SLICE_SIZE  balanceenc slice-size, bytes per slice (default 600; 0 = one per frame)
here=$(cd "$(dirname "$0")" && pwd)
BUILD_DIR=${BUILD_DIR:-$here/../build}
export GST_PLUGIN_PATH="$BUILD_DIR/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
SOURCE=${SOURCE:-videotestsrc is-live=true pattern=ball}
WIDTH=${WIDTH:-1024}
HEIGHT=${HEIGHT:-600}
FPS=${FPS:-30}
QUALITY=${QUALITY:-75}
KEY_INT_MAX=${KEY_INT_MAX:-0}
OUT_DIR=${OUT_DIR:-./frames}
RAW_CAPS="video/x-raw,format=RGBA,width=$WIDTH,height=$HEIGHT,framerate=$FPS/1"
PAYLOADER=${PAYLOADER:-rtpbalancepay}
SLICE_SIZE=${SLICE_SIZE:-600}
if [ "$PAYLOADER" = rtpgstpay ]; then
  DEPAYLOADER=${DEPAYLOADER:-rtpgstdepay}
  ENCODING_NAME=${ENCODING_NAME:-X-GST}
  MEDIA=${MEDIA:-application}
else
  DEPAYLOADER=${DEPAYLOADER:-rtpbalancedepay}
  ENCODING_NAME=${ENCODING_NAME:-X-BALANCE}
  MEDIA=${MEDIA:-video}
fi
# rtpgstpay resends the caps once a second (config-interval); other payloaders
# have no such property.
if [ "$PAYLOADER" = rtpgstpay ]; then PAYLOADER_OPTS=${PAYLOADER_OPTS:-config-interval=1}; else PAYLOADER_OPTS=${PAYLOADER_OPTS:-}; fi
# The payload type and its retransmission payload type (RFC 4588), as
# rtprtxsend and rtprtxreceive want the pair.
PT=96
RTX_PT=97
RTX_PT_MAP="application/x-rtp-pt-map,$PT=(uint)$RTX_PT"
RTP_CAPS="application/x-rtp,media=(string)$MEDIA,clock-rate=(int)90000,encoding-name=(string)$ENCODING_NAME,payload=(int)$PT,rtcp-fb-nack=(boolean)true,rtcp-fb-nack-pli=(boolean)true"
# The client program with retransmission (tools/rtp-client), when built.
RTP_CLIENT=${RTP_CLIENT:-$BUILD_DIR/tools/rtp-client/rtp-client}

# The client's sink: a window where there is a display, numbered PNGs otherwise.
client_sink() {
  if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
    echo "videoconvert ! autovideosink sync=false"
  else
    mkdir -p "$OUT_DIR"
    echo "videoconvert ! pngenc ! multifilesink location=$OUT_DIR/frame-%05d.png"
  fi
}

