// SPDX-License-Identifier: LGPL-2.1-or-later
// Prediction and the binary model file; see error_model.h.
#include "control/error_model.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace balance {

namespace {

int clamp_level(int level) { return level < 0 ? 0 : (level > kMaxLevel ? kMaxLevel : level); }

double non_negative(double v) { return std::isfinite(v) && v > 0.0 ? v : 0.0; }

double dot(const CubicFit &f, const double *terms) {
  double s = 0.0;
  for (int i = 0; i < kCubicTerms; ++i) s += f.coef[i] * terms[i];
  return non_negative(s);
}

// A fit family over the alpha grid at alpha, interpolated linearly.  The two
// neighbours' dot products in one loop: two independent chains of additions
// (each in the order of dot()), so the same values in about half the time.
double at_alpha(const std::array<CubicFit, kNumAlphas> &fits, const double *terms, const AlphaBracket &b) {
  if (b.t <= 0.0) return dot(fits[b.k], terms);
  const double *c0 = fits[b.k].coef.data(), *c1 = fits[b.k + 1].coef.data();
  double s0 = 0.0, s1 = 0.0;
  for (int i = 0; i < kCubicTerms; ++i) {
    s0 += c0[i] * terms[i];
    s1 += c1[i] * terms[i];
  }
  return (1.0 - b.t) * non_negative(s0) + b.t * non_negative(s1);
}

double factor_at(const std::array<double, kNumAlphas> &g, const AlphaBracket &b) { return at_grid(g.data(), b); }

int clamp_target(const BlockFeatures &f, int target) {
  return target < f.level ? f.level : (target > kMaxLevel ? kMaxLevel : target);
}

constexpr char kMagic[8] = {'B', 'A', 'L', 'E', 'R', 'R', 'M', 'D'};
constexpr size_t kHeaderBytes = 8 + 4 * 4 + 8 * kNumAlphas;
// Per target level: the unquantized fit, 16 quantized fits, 16 RMS factors.
constexpr size_t kTargetBytes = (1 + kNumAlphas) * kCubicTerms * 8 + kNumAlphas * 8;
constexpr size_t level_bytes(int l) { return 8 + 4 * 8 + (kNumLevels - l) * kTargetBytes; }
constexpr size_t kTargetPairs = kNumLevels * (kNumLevels + 1) / 2;  // (l, m) with m >= l
constexpr size_t kSizeBytes = 8 + kTargetPairs * kNumAlphas * 8;
constexpr size_t file_size(size_t sizes) {
  size_t n = kHeaderBytes + 4 + sizes * kSizeBytes + 8;
  for (int l = 0; l < kNumLevels; ++l) n += level_bytes(l);
  return n;
}
constexpr size_t kMaxFileBytes = file_size(ErrorModel::kMaxSizes);

bool valid_factor(double g) { return g >= ErrorModel::kMinRmsFactor && g <= ErrorModel::kMaxRmsFactor; }

uint64_t fnv1a(const uint8_t *p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void f64(double d) {
    uint64_t v;
    std::memcpy(&v, &d, 8);
    u64(v);
  }
  std::vector<uint8_t> out;
};

class Reader {
 public:
  Reader(const uint8_t *p, size_t n) : p_(p), n_(n) {}
  uint32_t u32() {
    need(4);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t u64() {
    need(8);
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += 8;
    return v;
  }
  double f64(const char *what) {
    const uint64_t v = u64();
    double d;
    std::memcpy(&d, &v, 8);
    if (!std::isfinite(d)) throw ModelFileError(std::string("error model file: non-finite value in ") + what);
    return d;
  }

 private:
  void need(size_t k) {
    if (pos_ + k > n_) throw ModelFileError("error model file: truncated");
  }
  const uint8_t *p_;
  size_t n_, pos_ = 0;
};

void write_fit(Writer &w, const CubicFit &f) {
  for (double c : f.coef) w.f64(c);
}

void read_fit(Reader &r, CubicFit &f) {
  for (double &c : f.coef) {
    c = r.f64("coefficients");
    if (std::fabs(c) > ErrorModel::kMaxCoefficient) {
      std::ostringstream s;
      s << "error model file: implausible fit coefficient " << c << " (above " << ErrorModel::kMaxCoefficient
        << " in magnitude)";
      throw ModelFileError(s.str());
    }
  }
}

}  // namespace

BlockFeatures ErrorModel::features(int level, double sl, double slm1) const {
  BlockFeatures f;
  f.level = clamp_level(level);
  const LevelModel &m = levels_[f.level];
  // Above the training box: back onto it along the ray through the origin
  // (header comment); infinities and NaN are left to AxisRange's clamping.
  double s = 1.0;
  if (std::isfinite(sl) && m.x.hi > 0.0 && sl > m.x.hi) s = std::max(s, sl / m.x.hi);
  if (std::isfinite(slm1) && m.y.hi > 0.0 && slm1 > m.y.hi) s = std::max(s, slm1 / m.y.hi);
  s = std::min(s, kMaxScale);
  f.scale = s;
  cubic_terms(m.x.normalize(sl / s), m.y.normalize(slm1 / s), f.terms);
  return f;
}

// Each of the three: the minimum over the fits of levels f.level..target, so
// the prediction never rises with the target level.
double ErrorModel::predict(const BlockFeatures &f, int target) const {
  const LevelModel &m = levels_[f.level];
  double best = dot(m.ahead[f.level], f.terms);
  for (int j = f.level + 1, t = clamp_target(f, target); j <= t; ++j) best = std::min(best, dot(m.ahead[j], f.terms));
  return f.scale * best;
}

double ErrorModel::predict_quantized(const BlockFeatures &f, int target, double alpha) const {
  const LevelModel &m = levels_[f.level];
  const AlphaBracket b = alpha_bracket(clamp_alpha(alpha) / f.scale);
  double best = at_alpha(m.q_ahead[f.level], f.terms, b);
  for (int j = f.level + 1, t = clamp_target(f, target); j <= t; ++j)
    best = std::min(best, at_alpha(m.q_ahead[j], f.terms, b));
  return f.scale * best;
}

double ErrorModel::frame_term(const BlockFeatures &f, int target, double alpha) const {
  return frame_term(f, target, alpha_point(alpha));
}

double ErrorModel::frame_term(const BlockFeatures &f, int target, const AlphaPoint &alpha) const {
  const LevelModel &m = levels_[f.level];
  // Most blocks are inside the training box (scale 1): the point's own bracket.
  const AlphaBracket b = f.scale == 1.0 ? alpha.grid : alpha_bracket(alpha.alpha / f.scale);
  double best = factor_at(m.rms[f.level], b) * at_alpha(m.q_ahead[f.level], f.terms, b);
  for (int j = f.level + 1, t = clamp_target(f, target); j <= t; ++j)
    best = std::min(best, factor_at(m.rms[j], b) * at_alpha(m.q_ahead[j], f.terms, b));
  return f.scale * best;
}

double ErrorModel::sigma_r(int level, double sl, double slm1) const {
  const BlockFeatures f = features(level, sl, slm1);
  return predict(f, f.level);
}

double ErrorModel::sigma_r_next(int level, double sl, double slm1) const {
  const BlockFeatures f = features(level, sl, slm1);
  return predict(f, f.level + 1);
}

double ErrorModel::sigma_r_quantized(int level, double sl, double slm1, double alpha) const {
  const BlockFeatures f = features(level, sl, slm1);
  return predict_quantized(f, f.level, alpha);
}

double ErrorModel::sigma_r_next_quantized(int level, double sl, double slm1, double alpha) const {
  const BlockFeatures f = features(level, sl, slm1);
  return predict_quantized(f, f.level + 1, alpha);
}

double ErrorModel::rms_factor(int level, int target, double alpha) const {
  const int l = clamp_level(level);
  const int t = target < l ? l : (target > kMaxLevel ? kMaxLevel : target);
  return factor_at(levels_[l].rms[t], alpha_bracket(alpha));
}

ErrorModel ErrorModel::heuristic() {
  // Inputs normalized over [0, 255]: x = 127.5 + 127.5 u, so a x = a 127.5 + a 127.5 u.
  constexpr double mid = 127.5, half = 127.5;
  auto linear = [&](double a, double constant = 0.0) {
    CubicFit f;
    f.coef[0] = a * mid + constant;
    f.coef[1] = a * half;
    return f;
  };
  ErrorModel model;
  const auto &grid = alpha_grid();
  for (int l = 0; l < kNumLevels; ++l) {
    LevelModel &m = model.levels_[l];
    m.x = {0.0, 255.0};
    m.y = {0.0, 255.0};
    for (int t = l; t < kNumLevels; ++t) {
      const double a = t == kMaxLevel ? 0.0 : std::pow(0.5, t - l);
      m.ahead[t] = linear(a);
      for (int k = 0; k < kNumAlphas; ++k) {
        // A uniform quantizer's error is alpha / sqrt(12) per coefficient it
        // does not zero; assume a quarter of the 64 survive.
        m.q_ahead[t][k] = linear(a, 0.25 * grid[k] / std::sqrt(12.0));
      }
    }
  }
  return model;
}

size_t ErrorModel::file_bytes(size_t sizes) { return file_size(sizes); }

void ErrorModel::set_sizes(std::vector<SizeCalibration> sizes) {
  if (sizes.size() > kMaxSizes) throw std::invalid_argument("error model: too many calibrated frame sizes");
  for (size_t i = 0; i < sizes.size(); ++i) {
    const double p = sizes[i].pixels;
    if (!(std::isfinite(p) && p > 0.0) || (i > 0 && !(p > sizes[i - 1].pixels)))
      throw std::invalid_argument("error model: calibrated frame sizes must be positive and increasing");
    for (int l = 0; l < kNumLevels; ++l)
      for (int t = l; t < kNumLevels; ++t)
        for (double g : sizes[i].rms[l][t])
          if (!valid_factor(g)) throw std::invalid_argument("error model: RMS factor out of range");
  }
  sizes_ = std::move(sizes);
}

ErrorModel ErrorModel::for_frame(double pixels) const {
  ErrorModel m = *this;
  if (sizes_.empty() || !(std::isfinite(pixels) && pixels > 0.0)) return m;
  // Bracket in log(pixels); outside the calibrated range the nearest size.
  size_t hi = 0;
  while (hi < sizes_.size() && sizes_[hi].pixels < pixels) ++hi;
  const size_t lo = hi == 0 ? 0 : hi - 1;
  hi = std::min(hi, sizes_.size() - 1);
  double w = 0.0;
  if (hi != lo) w = std::log(pixels / sizes_[lo].pixels) / std::log(sizes_[hi].pixels / sizes_[lo].pixels);
  w = std::clamp(w, 0.0, 1.0);
  for (int l = 0; l < kNumLevels; ++l)
    for (int t = l; t < kNumLevels; ++t)
      for (int k = 0; k < kNumAlphas; ++k)
        m.levels_[l].rms[t][k] = (1.0 - w) * sizes_[lo].rms[l][t][k] + w * sizes_[hi].rms[l][t][k];
  return m;
}

std::vector<uint8_t> ErrorModel::serialize() const {
  Writer w;
  w.out.insert(w.out.end(), kMagic, kMagic + 8);
  w.u32(kFileVersion);
  w.u32(kNumLevels);
  w.u32(kNumAlphas);
  w.u32(kCubicTerms);
  for (double a : alpha_grid()) w.f64(a);
  for (int l = 0; l < kNumLevels; ++l) {
    const LevelModel &m = levels_[l];
    w.u64(m.samples);
    w.f64(m.x.lo);
    w.f64(m.x.hi);
    w.f64(m.y.lo);
    w.f64(m.y.hi);
    for (int t = l; t < kNumLevels; ++t) {
      write_fit(w, m.ahead[t]);
      for (const auto &f : m.q_ahead[t]) write_fit(w, f);
      for (double g : m.rms[t]) w.f64(g);
    }
  }
  w.u32(static_cast<uint32_t>(sizes_.size()));
  for (const SizeCalibration &c : sizes_) {
    w.f64(c.pixels);
    for (int l = 0; l < kNumLevels; ++l)
      for (int t = l; t < kNumLevels; ++t)
        for (double g : c.rms[l][t]) w.f64(g);
  }
  w.u64(fnv1a(w.out.data(), w.out.size()));
  return std::move(w.out);
}

ErrorModel ErrorModel::deserialize(const uint8_t *data, size_t size) {
  if (size < 8 || std::memcmp(data, kMagic, 8) != 0) throw ModelFileError("not a balance error model file (bad magic)");
  Reader r(data, size);
  r.u64();  // magic, checked above
  const uint32_t version = r.u32();
  if (version != kFileVersion) {
    std::ostringstream s;
    s << "error model file: unsupported version " << version << " (this build reads " << kFileVersion
      << (version < kFileVersion ? "; older models look one level ahead only: retrain with tools/train-model)" : ")");
    throw ModelFileError(s.str());
  }
  const uint32_t levels = r.u32(), alphas = r.u32(), terms = r.u32();
  if (levels != kNumLevels || alphas != kNumAlphas || terms != kCubicTerms) {
    std::ostringstream s;
    s << "error model file: mismatched layout (" << levels << " levels, " << alphas << " alphas, " << terms
      << " terms; this build needs " << kNumLevels << ", " << kNumAlphas << ", " << kCubicTerms << ")";
    throw ModelFileError(s.str());
  }
  if (size < file_size(0)) throw ModelFileError("error model file: truncated");
  // The size count sits at a fixed offset (after the levels): the exact size
  // is known before the hash is checked.
  const size_t count_at = file_size(0) - 12;
  uint32_t count = 0;
  for (int i = 0; i < 4; ++i) count |= static_cast<uint32_t>(data[count_at + i]) << (8 * i);
  if (count > kMaxSizes) throw ModelFileError("error model file: too many calibrated frame sizes");
  if (size < file_size(count)) throw ModelFileError("error model file: truncated");
  if (size > file_size(count)) throw ModelFileError("error model file: unexpected trailing data");
  uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= static_cast<uint64_t>(data[size - 8 + i]) << (8 * i);
  if (stored != fnv1a(data, size - 8)) throw ModelFileError("error model file: corrupt (checksum mismatch)");

  const auto &grid = alpha_grid();
  for (int k = 0; k < kNumAlphas; ++k) {
    const double a = r.f64("alpha grid");
    if (std::fabs(a - grid[k]) > 1e-9 * grid[k])
      throw ModelFileError("error model file: mismatched alpha grid (fitted at other alphas)");
  }
  ErrorModel model;
  for (int l = 0; l < kNumLevels; ++l) {
    LevelModel &m = model.levels_[l];
    m.samples = r.u64();
    m.x.lo = r.f64("ranges");
    m.x.hi = r.f64("ranges");
    m.y.lo = r.f64("ranges");
    m.y.hi = r.f64("ranges");
    if (m.x.lo > m.x.hi || m.y.lo > m.y.hi)
      throw ModelFileError("error model file: inverted training range at level " + std::to_string(l));
    for (int t = l; t < kNumLevels; ++t) {
      read_fit(r, m.ahead[t]);
      for (auto &f : m.q_ahead[t]) read_fit(r, f);
      for (double &g : m.rms[t]) {
        g = r.f64("RMS factors");
        if (!valid_factor(g))
          throw ModelFileError("error model file: RMS factor out of range at level " + std::to_string(l));
      }
    }
  }
  r.u32();  // the size count, read above
  std::vector<SizeCalibration> sizes(count);
  for (SizeCalibration &c : sizes) {
    c.pixels = r.f64("calibrated frame sizes");
    for (int l = 0; l < kNumLevels; ++l)
      for (int t = l; t < kNumLevels; ++t)
        for (double &g : c.rms[l][t]) g = r.f64("RMS factors");
  }
  try {
    model.set_sizes(std::move(sizes));
  } catch (const std::invalid_argument &e) {
    throw ModelFileError(std::string("error model file: ") + e.what());
  }
  return model;
}

void ErrorModel::save(const std::string &path) const {
  const std::vector<uint8_t> bytes = serialize();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw ModelFileError("cannot write error model file '" + path + "'");
  f.write(reinterpret_cast<const char *>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) throw ModelFileError("writing error model file '" + path + "' failed");
}

ErrorModel ErrorModel::load(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ModelFileError("cannot open error model file '" + path + "'");
  // A file larger than any model is rejected before it is read into memory.
  f.seekg(0, std::ios::end);
  const std::streamoff length = f.tellg();
  if (length < 0) throw ModelFileError("cannot read error model file '" + path + "'");
  if (static_cast<size_t>(length) > kMaxFileBytes)
    throw ModelFileError("error model file: unexpected trailing data (file too large): '" + path + "'");
  f.seekg(0, std::ios::beg);
  std::vector<uint8_t> bytes(static_cast<size_t>(length));
  f.read(reinterpret_cast<char *>(bytes.data()), length);
  if (!f) throw ModelFileError("reading error model file '" + path + "' failed");
  try {
    return deserialize(bytes.data(), bytes.size());
  } catch (const ModelFileError &e) {
    throw ModelFileError(std::string(e.what()) + ": '" + path + "'");
  }
}

}  // namespace balance
