// SPDX-License-Identifier: LGPL-2.1-or-later
// See floor_report.h.
#include "tools/train-model/floor_report.h"

#include <cstdio>
#include <sstream>

#include "tools/common/json_writer.h"

namespace balance {

void FloorReport::add(const std::string &size, const std::string &source, const ErrorModel &sized,
                      const std::vector<BlockSample> &samples) {
  add_floor_sums(sized, samples, cells_[{size, source.substr(source.find_last_of('/') + 1)}]);
}

void FloorReport::print() const {
  const int ks[] = {0, 1, 2, 4, 8, kNumAlphas - 1};
  std::printf(
      "\n## The quantization floor (held-out poses)\n\nE of the blocks at level 7 as predicted from level l, over "
      "their measured quantization error at level 7: sqrt(sum frame_term^2 / sum true^2) "
      "(control/training_set.h, add_floor_sums; 1 = unbiased):\n\n| size | source | level |");
  for (int k : ks) std::printf(" a=%.3g |", alpha_grid()[k]);
  std::printf("\n|---|---|---|");
  for (size_t i = 0; i < sizeof ks / sizeof ks[0]; ++i) std::printf("---|");
  std::printf("\n");
  for (const auto &[key, t] : cells_)
    for (int l = kFloorFirstLevel; l < kNumLevels; ++l) {
      std::printf("| %s | %s | %d |", key.first.c_str(), key.second.c_str(), l);
      for (int k : ks) std::printf(" %.3f |", t[l][k].ratio());
      std::printf("\n");
    }
}

void FloorReport::write_series_json(const std::string &path, const std::string &title) const {
  std::ostringstream text;
  JsonWriter j(text, 0);
  j.begin_object().key("title").value(title).key("xlabel").value("alpha").key("ylabel");
  j.value("predicted / measured E at level 7").key("logx").value(true);
  j.key("band").begin_array().value(0.7).value(1.3).end_array();
  j.key("series").begin_array();
  for (const auto &[key, t] : cells_)
    for (int l = 5; l < kNumLevels; ++l) {
      j.begin_object().key("panel").value(key.first).key("label");
      j.value(key.second + ", from level " + std::to_string(l));
      j.key("x").begin_array();
      for (int k = 0; k < kNumAlphas; ++k) j.value(alpha_grid()[k]);
      j.end_array().key("y").begin_array();
      for (int k = 0; k < kNumAlphas; ++k) j.value(t[l][k].ratio());
      j.end_array().end_object();
    }
  j.end_array().end_object();
  write_text_file(path, text.str());
}

}  // namespace balance
