# SPDX-License-Identifier: LGPL-2.1-or-later
# Shared settings of the pipeline scripts (sourced, not run).  All optional:
#   BUILD_DIR    meson build directory with the plugins in gst/ and the
#                programs tools/rtp-server, tools/rtp-client (default: ../build)
#   VOLUME       a volume file for volraysrc (location=...; .nhdr, .nrrd, .nii,
#                .nii.gz, .raw); unset: the built-in supernova
#   VOLRAY_OPTS  more volraysrc properties, e.g. "transfer-function=bone" or
#                "dataset=marschner-lobb dataset-size=128"
#   NAV_OPTS     volraynav properties of the client scripts, e.g. the view to
#                start from: "azimuth=120 elevation=10" (sent as the first
#                request) or "transfer-function=bone"
#   SOURCE       a whole source description instead of volraysrc (e.g.
#                "videotestsrc is-live=true"; no frame requests then)
#   WIDTH HEIGHT FPS   frame size and rate (1024 600 30)
#   LATENCY      balanceenc's target latency in ms, request to arrival (150:
#                at 1024x600 frames still refine 5 to 9 iterations on
#                llvmpipe, the software renderer, on 2 cores)
#   QUALITY      0 (default): adaptive, alpha per frame against the estimated
#                bandwidth; 1..100: a fixed JPEG-like quality (the baselines)
#   BANDWIDTH    start value of the bandwidth estimate in bytes/s until the
#                network says more (default 2e6, balanceenc's)
#   KEY_INT_MAX  key frame at least every this many frames (UDP 0: key frames
#                on request (PLI); TCP 30: a client joins at the next one)
#   SLICE_SIZE   bytes per independently decodable slice (UDP 600; TCP 0)
#   REQUEST_PORT where volraysrc receives frame requests (default PORT+10)
#   OUT_DIR      where a client without a display writes PNGs (./frames)
#   FRAME_MESSAGES=1  the server prints every balanceenc-frame message
#   STATUS       seconds between the server's status lines (5; 0: none)
here=$(cd "$(dirname "$0")" && pwd)
BUILD_DIR=${BUILD_DIR:-$here/../build}
export GST_PLUGIN_PATH="$BUILD_DIR/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
WIDTH=${WIDTH:-1024}
HEIGHT=${HEIGHT:-600}
FPS=${FPS:-30}
LATENCY=${LATENCY:-150}
QUALITY=${QUALITY:-0}
BANDWIDTH=${BANDWIDTH:-2e6}
OUT_DIR=${OUT_DIR:-./frames}
STATUS=${STATUS:-5}
RAW_CAPS="video/x-raw,format=RGBA,width=$WIDTH,height=$HEIGHT,framerate=$FPS/1"
# The payload type and its retransmission type (RFC 4588), as rtprtxsend and
# rtprtxreceive pair them.
PT=96
RTX_PT=97
TWCC_URI="http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01"
# rtpbalancepay's stream; NACK and PLI allowed (AVPF), and the transport-wide
# sequence number extension, whose presence makes the receiving rtpbin send
# TWCC feedback.
RTP_CAPS="application/x-rtp,media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE,payload=(int)$PT,rtcp-fb-nack=(boolean)true,rtcp-fb-nack-pli=(boolean)true,extmap-1=(string)\"$TWCC_URI\""
RTP_STREAM_CAPS="application/x-rtp-stream,media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE,payload=(int)$PT"
RTP_SERVER=${RTP_SERVER:-$BUILD_DIR/tools/rtp-server/rtp-server}
RTP_CLIENT=${RTP_CLIENT:-$BUILD_DIR/tools/rtp-client/rtp-client}

# The source, with the frame request receiver options $1 for volraysrc.
source_desc() {
  if [ -n "${SOURCE:-}" ]; then echo "$SOURCE"; return; fi
  if [ -n "${VOLUME:-}" ]; then volume="location=$VOLUME"; else volume="dataset=supernova"; fi
  echo "volraysrc is-live=true $volume ${VOLRAY_OPTS:-} $1"
}

# balanceenc, named enc (tools/rtp-server hooks its feedback to it).
encoder_desc() {
  echo "balanceenc name=enc quality=$QUALITY latency=$LATENCY bandwidth=$BANDWIDTH key-int-max=$KEY_INT_MAX slice-size=$SLICE_SIZE"
}

# The client's sink: a window where there is a display, numbered PNGs otherwise.
client_sink() {
  if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
    echo "videoconvert ! autovideosink sync=false"
  else
    mkdir -p "$OUT_DIR"
    echo "videoconvert ! pngenc ! multifilesink location=$OUT_DIR/frame-%05d.png"
  fi
}

need_program() {
  [ -x "$1" ] && return 0
  echo "$(basename "$0"): $1 is not built (ninja -C $BUILD_DIR)" >&2
  exit 1
}

server_flags() {
  flags="--status $STATUS"
  [ "${FRAME_MESSAGES:-0}" = 1 ] && flags="$flags --print-frames"
  echo "$flags"
}
