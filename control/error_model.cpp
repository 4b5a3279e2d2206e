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

double eval_at(const LevelModel& m, const CubicFit& f, double x, double y) {
  return non_negative(f.eval(m.x, m.y, x, y));
}

double eval_alpha(const LevelModel& m, const std::array<CubicFit, kNumAlphas>& fits, double x,
                  double y, double alpha) {
  const AlphaBracket b = alpha_bracket(alpha);
  const double lo = eval_at(m, fits[b.k], x, y);
  if (b.t <= 0.0) return lo;
  const double hi = eval_at(m, fits[b.k + 1], x, y);
  return (1.0 - b.t) * lo + b.t * hi;
}

constexpr char kMagic[8] = {'B', 'A', 'L', 'E', 'R', 'R', 'M', 'D'};
constexpr size_t kFitsPerLevel = 2 + 2 * kNumAlphas;
constexpr size_t kHeaderBytes = 8 + 4 * 4 + 8 * kNumAlphas;
constexpr size_t kLevelBytes = 8 + 4 * 8 + kFitsPerLevel * kCubicTerms * 8 + 2 * kNumAlphas * 8;
constexpr size_t kFileBytes = kHeaderBytes + kNumLevels * kLevelBytes + 8;

uint64_t fnv1a(const uint8_t* p, size_t n) {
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
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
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
  double f64(const char* what) {
    const uint64_t v = u64();
    double d;
    std::memcpy(&d, &v, 8);
    if (!std::isfinite(d))
      throw ModelFileError(std::string("error model file: non-finite value in ") + what);
    return d;
  }

 private:
  void need(size_t k) {
    if (pos_ + k > n_) throw ModelFileError("error model file: truncated");
  }
  const uint8_t* p_;
  size_t n_, pos_ = 0;
};

void write_fit(Writer& w, const CubicFit& f) {
  for (double c : f.coef) w.f64(c);
}

void read_fit(Reader& r, CubicFit& f) {
  for (double& c : f.coef) c = r.f64("coefficients");
}

}  // namespace

double ErrorModel::sigma_r(int level, double sl, double slm1) const {
  const LevelModel& m = levels_[clamp_level(level)];
  return eval_at(m, m.current, sl, slm1);
}

double ErrorModel::sigma_r_next(int level, double sl, double slm1) const {
  const LevelModel& m = levels_[clamp_level(level)];
  return eval_at(m, m.next, sl, slm1);
}

double ErrorModel::sigma_r_quantized(int level, double sl, double slm1, double alpha) const {
  const LevelModel& m = levels_[clamp_level(level)];
  return eval_alpha(m, m.q_current, sl, slm1, alpha);
}

double ErrorModel::sigma_r_next_quantized(int level, double sl, double slm1, double alpha) const {
  const LevelModel& m = levels_[clamp_level(level)];
  return eval_alpha(m, m.q_next, sl, slm1, alpha);
}

double ErrorModel::rms_factor(int level, double alpha, bool next) const {
  const LevelModel& m = levels_[clamp_level(level)];
  const auto& g = next ? m.q_next_rms : m.q_current_rms;
  const AlphaBracket b = alpha_bracket(alpha);
  if (b.t <= 0.0) return g[b.k];
  return (1.0 - b.t) * g[b.k] + b.t * g[b.k + 1];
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
  const auto& grid = alpha_grid();
  for (int l = 0; l < kNumLevels; ++l) {
    LevelModel& m = model.levels_[l];
    m.x = {0.0, 255.0};
    m.y = {0.0, 255.0};
    const double cur = l == kMaxLevel ? 0.0 : 1.0;
    const double nxt = l >= kMaxLevel - 1 ? 0.0 : 0.5;
    m.current = linear(cur);
    m.next = linear(nxt);
    for (int k = 0; k < kNumAlphas; ++k) {
      // A uniform quantizer's error is alpha / sqrt(12) per coefficient it
      // does not zero; assume a quarter of the 64 survive.
      const double q = 0.25 * grid[k] / std::sqrt(12.0);
      m.q_current[k] = linear(cur, q);
      m.q_next[k] = linear(nxt, q);
    }
  }
  return model;
}

std::vector<uint8_t> ErrorModel::serialize() const {
  Writer w;
  w.out.insert(w.out.end(), kMagic, kMagic + 8);
  w.u32(kFileVersion);
  w.u32(kNumLevels);
  w.u32(kNumAlphas);
  w.u32(kCubicTerms);
  for (double a : alpha_grid()) w.f64(a);
  for (const LevelModel& m : levels_) {
    w.u64(m.samples);
    w.f64(m.x.lo);
    w.f64(m.x.hi);
    w.f64(m.y.lo);
    w.f64(m.y.hi);
    write_fit(w, m.current);
    write_fit(w, m.next);
    for (const auto& f : m.q_current) write_fit(w, f);
    for (const auto& f : m.q_next) write_fit(w, f);
    for (double g : m.q_current_rms) w.f64(g);
    for (double g : m.q_next_rms) w.f64(g);
  }
  w.u64(fnv1a(w.out.data(), w.out.size()));
  return std::move(w.out);
}

ErrorModel ErrorModel::deserialize(const uint8_t* data, size_t size) {
  if (size < 8 || std::memcmp(data, kMagic, 8) != 0)
    throw ModelFileError("not a balance error model file (bad magic)");
  Reader r(data, size);
  r.u64();  // magic, checked above
  const uint32_t version = r.u32();
  if (version != kFileVersion) {
    std::ostringstream s;
    s << "error model file: unsupported version " << version << " (this build reads "
      << kFileVersion << ")";
    throw ModelFileError(s.str());
  }
  const uint32_t levels = r.u32(), alphas = r.u32(), terms = r.u32();
  if (levels != kNumLevels || alphas != kNumAlphas || terms != kCubicTerms) {
    std::ostringstream s;
    s << "error model file: mismatched layout (" << levels << " levels, " << alphas << " alphas, "
      << terms << " terms; this build needs " << kNumLevels << ", " << kNumAlphas << ", "
      << kCubicTerms << ")";
    throw ModelFileError(s.str());
  }
  if (size < kFileBytes) throw ModelFileError("error model file: truncated");
  if (size > kFileBytes) throw ModelFileError("error model file: unexpected trailing data");
  uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= static_cast<uint64_t>(data[size - 8 + i]) << (8 * i);
  if (stored != fnv1a(data, size - 8))
    throw ModelFileError("error model file: corrupt (checksum mismatch)");

  const auto& grid = alpha_grid();
  for (int k = 0; k < kNumAlphas; ++k) {
    const double a = r.f64("alpha grid");
    if (std::fabs(a - grid[k]) > 1e-9 * grid[k])
      throw ModelFileError("error model file: mismatched alpha grid (fitted at other alphas)");
  }
  ErrorModel model;
  for (int l = 0; l < kNumLevels; ++l) {
    LevelModel& m = model.levels_[l];
    m.samples = r.u64();
    m.x.lo = r.f64("ranges");
    m.x.hi = r.f64("ranges");
    m.y.lo = r.f64("ranges");
    m.y.hi = r.f64("ranges");
    if (m.x.lo > m.x.hi || m.y.lo > m.y.hi)
      throw ModelFileError("error model file: inverted training range at level " +
                           std::to_string(l));
    read_fit(r, m.current);
    read_fit(r, m.next);
    for (auto& f : m.q_current) read_fit(r, f);
    for (auto& f : m.q_next) read_fit(r, f);
    for (auto* factors : {&m.q_current_rms, &m.q_next_rms})
      for (double& g : *factors) {
        g = r.f64("RMS factors");
        if (!(g >= ErrorModel::kMinRmsFactor && g <= ErrorModel::kMaxRmsFactor))
          throw ModelFileError("error model file: RMS factor out of range at level " + std::to_string(l));
      }
  }
  return model;
}

void ErrorModel::save(const std::string& path) const {
  const std::vector<uint8_t> bytes = serialize();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw ModelFileError("cannot write error model file '" + path + "'");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) throw ModelFileError("writing error model file '" + path + "' failed");
}

ErrorModel ErrorModel::load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ModelFileError("cannot open error model file '" + path + "'");
  // A file larger than any model is rejected before it is read into memory.
  f.seekg(0, std::ios::end);
  const std::streamoff length = f.tellg();
  if (length < 0) throw ModelFileError("cannot read error model file '" + path + "'");
  if (static_cast<size_t>(length) > kFileBytes)
    throw ModelFileError("error model file: unexpected trailing data (file too large): '" + path +
                         "'");
  f.seekg(0, std::ios::beg);
  std::vector<uint8_t> bytes(static_cast<size_t>(length));
  f.read(reinterpret_cast<char*>(bytes.data()), length);
  if (!f) throw ModelFileError("reading error model file '" + path + "' failed");
  try {
    return deserialize(bytes.data(), bytes.size());
  } catch (const ModelFileError& e) {
    throw ModelFileError(std::string(e.what()) + ": '" + path + "'");
  }
}

}  // namespace balance
