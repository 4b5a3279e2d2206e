// SPDX-License-Identifier: LGPL-2.1-or-later
// See refinement_outlook.h for the method.
#include "control/refinement_outlook.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>

#include "codec/block_levels.h"
#include "control/frame_error.h"

namespace balance {

namespace {

struct Candidate {
  double score;
  uint32_t block;
  // Higher score first, ties by the lower block index (as plan_sampling).
  bool operator<(const Candidate &o) const { return score != o.score ? score < o.score : block > o.block; }
};

double score_of(const OutlookInput &in, uint32_t b, int level) {
  if (in.criterion == SamplingCriterion::LevelOnly) return kMaxLevel - level;
  return in.model->predict(in.features[b], level);
}

}  // namespace

double Outlook::best_error() const { return best < 0 ? NAN : points[static_cast<size_t>(best)].error; }

Outlook refinement_outlook(const OutlookInput &in) {
  const BlockView &v = in.blocks;
  if (v.count > 0 && (!v.levels || !in.features)) throw std::invalid_argument("refinement_outlook: null arrays");
  if (!in.model) throw std::invalid_argument("refinement_outlook: no model");
  Outlook out;
  const bool adaptive = !(in.fixed_alpha > 0.0);
  const bool sized = in.sizes && in.sizes->valid();
  const double alpha_cap = adaptive ? kAlphaMax : clamp_alpha(in.fixed_alpha);
  const double rate = std::isfinite(in.rays_per_s) && in.rays_per_s > 0.0 ? in.rays_per_s : 1.0;
  const double overhead = std::isfinite(in.overhead_per_iteration_s) ? std::max(0.0, in.overhead_per_iteration_s) : 0.0;
  const double margin = std::isfinite(in.timing_margin) ? std::max(1.0, in.timing_margin) : 1.0;

  std::vector<uint8_t> level(v.count);
  std::vector<Candidate> heap_storage;
  heap_storage.reserve(v.count);
  uint64_t frequencies = 0;
  for (size_t i = 0; i < v.count; ++i) {
    level[i] = static_cast<uint8_t>(std::min<int>(v.levels[i], kMaxLevel));
    frequencies += level_sample_count(level[i]);
    if (level[i] < kMaxLevel)
      heap_storage.push_back({score_of(in, static_cast<uint32_t>(i), level[i]), static_cast<uint32_t>(i)});
  }
  std::priority_queue<Candidate> heap(std::less<Candidate>(), std::move(heap_storage));

  // Iterations as plan_sampling() makes them: blocks in rank order, one level
  // each, a block that does not fit skipped for cheaper ones, the top block
  // always taken.  So the first point is exactly the next iteration's plan.
  uint64_t spent = 0;
  const uint64_t budget = std::max<uint64_t>(in.rays_per_iteration, 1);
  std::vector<Candidate> taken, skipped;
  int iterations = 0, evaluated = 0;
  while (!heap.empty()) {
    taken.clear();
    skipped.clear();
    uint64_t rays = 0;
    while (!heap.empty()) {
      const Candidate c = heap.top();
      heap.pop();
      const uint64_t cost = advance_cost_rays(level[c.block]);
      if (!taken.empty() && rays + cost > budget) {
        skipped.push_back(c);
        if (rays >= budget || budget - rays < advance_cost_rays(0)) break;  // nothing fits any more
        continue;
      }
      taken.push_back(c);
      rays += cost;
    }
    for (const Candidate &c : skipped) heap.push(c);
    for (const Candidate &c : taken) {
      const int l = level[c.block];
      frequencies += level_sample_count(l + 1) - level_sample_count(l);
      level[c.block] = static_cast<uint8_t>(l + 1);
      if (l + 1 < kMaxLevel) heap.push({score_of(in, c.block, l + 1), c.block});
    }
    spent += rays;
    ++iterations;
    // Points after iterations 1, 2, 3, 4, then about 40 % further apart each,
    // and at the end of refinement.
    if (iterations > 4 && iterations < evaluated * 1.4 && !heap.empty()) continue;
    evaluated = iterations;
    OutlookPoint p;
    p.rays = spent;
    p.iterations = iterations;
    p.seconds = (static_cast<double>(spent) / rate + iterations * overhead) * margin;
    p.bytes = byte_budgets(in.time_left_s, p.seconds, in.encode_s, in.link, in.safety).next;
    const double n = static_cast<double>(frequencies);
    const bool fits = sized ? in.sizes->predict(alpha_cap, n) <= p.bytes : p.bytes > 0.0;
    if (!fits) break;
    p.alpha = !adaptive ? alpha_cap : (sized ? in.sizes->alpha_for(p.bytes, n) : 1.0);
    double sum = 0.0;
    const AlphaPoint at = alpha_point(p.alpha);
    for (size_t i = 0; i < v.count; ++i) {
      const double t = block_frame_term(*in.model, v, in.features[i], i, level[i], at);
      sum += t * t;
    }
    p.error = v.count ? std::sqrt(sum / static_cast<double>(v.count)) : 0.0;
    if (out.best < 0 || p.error < out.points[static_cast<size_t>(out.best)].error)
      out.best = static_cast<int>(out.points.size());
    out.points.push_back(p);
  }
  return out;
}

}  // namespace balance
