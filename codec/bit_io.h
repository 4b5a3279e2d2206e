// MSB-first bit packing and the Exp-Golomb codes of the coefficient stream.
// Exp-Golomb order 0 (ITU-T H.264 9.1): v >= 0 is written as (len - 1) zero bits
// followed by the len-bit binary of v + 1.  Small values, which dominate quantized
// DCT data, take 1 bit (0), 3 bits (1, 2), 5 bits (3..6), ...
// The reader never reads past its buffer: it pads with zeros and records the
// overrun, and a code longer than kMaxCodeZeros zeros is rejected; callers check.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace balance {

class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t> &out) : out_(out) {}

  // n <= 32 bits of `bits` (the low ones).
  void put(uint32_t bits, int n) {
    acc_ = (acc_ << n) | (bits & ((n == 32) ? 0xFFFFFFFFu : ((1u << n) - 1u)));
    fill_ += n;
    while (fill_ >= 8) {
      fill_ -= 8;
      out_.push_back(static_cast<uint8_t>(acc_ >> fill_));
    }
  }
  void put_ue(uint32_t v) {
    const uint32_t x = v + 1;
    const int len = 32 - __builtin_clz(x);
    if (len > 1) put(0, len - 1);
    put(x, len);
  }
  // Sign-folded: 0, 1, -1, 2, -2, ... -> 0, 1, 2, 3, 4, ...
  void put_se(int32_t v) { put_ue(v > 0 ? 2u * static_cast<uint32_t>(v) - 1u : 2u * static_cast<uint32_t>(-v)); }
  // Pads the last byte with one bits.
  void flush() {
    if (fill_ > 0) put(0xFF, 8 - fill_);
  }

 private:
  std::vector<uint8_t> &out_;
  uint64_t acc_ = 0;
  int fill_ = 0;
};

class BitReader {
 public:
  static constexpr int kMaxCodeZeros = 24;

  BitReader(const uint8_t *data, size_t size) : data_(data), size_(size) {}

  uint32_t get(int n) {  // n <= 32
    refill();
    const uint32_t v = static_cast<uint32_t>(acc_ >> (64 - n));
    acc_ <<= n;
    fill_ -= n;
    return v;
  }
  uint32_t get_ue() {
    refill();
    if (acc_ == 0) return fail();
    const int zeros = __builtin_clzll(acc_);
    if (zeros > kMaxCodeZeros) return fail();
    acc_ <<= zeros;
    fill_ -= zeros;
    return get(zeros + 1) - 1u;
  }
  int32_t get_se() {
    const uint32_t u = get_ue();
    return (u & 1u) ? static_cast<int32_t>((u + 1u) / 2u) : -static_cast<int32_t>(u / 2u);
  }
  // True if more bits were consumed than the buffer holds, or a code was invalid.
  bool failed() const { return failed_ || consumed_bits() > 8 * size_; }
  size_t consumed_bits() const { return 8 * pos_ - static_cast<size_t>(fill_); }

 private:
  void refill() {
    while (fill_ <= 56) {
      const uint64_t byte = pos_ < size_ ? data_[pos_] : 0u;
      ++pos_;
      acc_ |= byte << (56 - fill_);
      fill_ += 8;
    }
  }
  uint32_t fail() {
    failed_ = true;
    acc_ = ~0ull;  // keeps later reads short and harmless
    return 0;
  }

  const uint8_t *data_;
  size_t size_;
  size_t pos_ = 0;
  uint64_t acc_ = 0;
  int fill_ = 0;
  bool failed_ = false;
};

}  // namespace balance
