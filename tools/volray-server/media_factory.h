// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's media factory: one media per client
// (gst_rtsp_media_factory_set_shared(FALSE)), built element by element,
//
//   volraysrc name=src ! video/x-raw,format=RGBA,... ! balanceenc name=enc ! rtpbalancepay name=pay0
//
// with the mount's volume, the configuration's frame size and encoder start
// values, and the user's extra properties (--source-options, --encoder-options)
// after them.  Each media is entered in the server's SessionRegistry while it
// lives, its balanceenc-frame messages read into it; its RTP sinks do not sync
// (see media_factory.cpp); with TWCC on, the payloader carries the
// transport-wide sequence number extension.
#pragma once

#include <gst/rtsp-server/rtsp-server.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tools/volray-server/server_config.h"
#include "tools/volray-server/session_registry.h"

namespace balance {

// "NAME=VALUE ..." (shell quoting) as property settings of `factory_name`'s
// elements.  Throws ServerError for a word that is not NAME=VALUE, a property
// the element does not have, or a value it cannot take.
using ElementOptions = std::vector<std::pair<std::string, std::string>>;
ElementOptions parse_element_options(const std::string &factory_name, const std::string &text,
                                     const std::string &option);

// Adds volraysrc name=src ! video/x-raw,format=RGBA,WIDTHxHEIGHT,FPS !
// balanceenc name=enc to `bin`, set up as every session's (the mount's
// volume, the configuration's frame size and encoder start values, then the
// user's options, with `slice_size`), and returns the balanceenc (owned by the
// bin), or nullptr when an element is missing or they do not link.  The RTSP
// media put rtpbalancepay after it, the web sessions an appsink.
GstElement *add_render_chain(GstBin *bin, const ServerConfig &config, const ServerMount &mount,
                             const ElementOptions &source_options, const ElementOptions &encoder_options,
                             int slice_size);

}  // namespace balance

G_BEGIN_DECLS

#define VOLRAY_TYPE_MEDIA_FACTORY (volray_media_factory_get_type())
G_DECLARE_FINAL_TYPE(VolrayMediaFactory, volray_media_factory, VOLRAY, MEDIA_FACTORY, GstRTSPMediaFactory)

G_END_DECLS

// Throws ServerError for bad --source-options / --encoder-options.
VolrayMediaFactory *volray_media_factory_new(const balance::ServerConfig &config, const balance::ServerMount &mount,
                                             std::shared_ptr<balance::SessionRegistry> registry);
