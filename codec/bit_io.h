// SPDX-License-Identifier: LGPL-2.1-or-later
// MSB-first bit packing and the Exp-Golomb codes of the coefficient stream.
// Exp-Golomb order 0 (ITU-T H.264 9.1): v >= 0 is written as (len - 1) zero bits
// followed by the len-bit binary of v + 1.  Small values, which dominate quantized
// DCT data, take 1 bit (0), 3 bits (1, 2), 5 bits (3..6), ...
// The reader never reads past its buffer: it pads with zeros and records the
// overrun, and a code longer than kMaxCodeZeros zeros is rejected; callers check.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace balance {

class BitWriter {
 public:
  // Appends to `out`; call flush() once at the end (it also trims `out`).
  explicit BitWriter(std::vector<uint8_t> &out) : out_(out), pos_(out.size()) { out_.resize(pos_ + 4096); }

  // n <= 32 bits of `bits` (the low ones).
  void put(uint32_t bits, int n) {
    acc_ = (acc_ << n) | (bits & (n == 32 ? 0xFFFFFFFFu : ((1u << n) - 1u)));
    fill_ += n;
    if (fill_ >= 32) {
      fill_ -= 32;
      const uint32_t w = __builtin_bswap32(static_cast<uint32_t>(acc_ >> fill_));
      if (pos_ + 4 > out_.size()) out_.resize(2 * out_.size());
      std::memcpy(out_.data() + pos_, &w, 4);
      pos_ += 4;
    }
  }
  void put_ue(uint32_t v) {
    const uint32_t x = v + 1;
    const int len = 32 - __builtin_clz(x);
    if (len <= 16) {
      put(x, 2 * len - 1);  // the len - 1 leading zeros are x's own high bits
    } else {
      put(0, len - 1);
      put(x, len);
    }
  }
  // Sign-folded: 0, 1, -1, 2, -2, ... -> 0, 1, 2, 3, 4, ...
  void put_se(int32_t v) { put_ue(v > 0 ? 2u * static_cast<uint32_t>(v) - 1u : 2u * static_cast<uint32_t>(-v)); }
  // Writes the pending bits, the last byte padded with one bits.
  void flush() {
    if (fill_ % 8) put(0xFF, 8 - fill_ % 8);
    out_.resize(pos_ + static_cast<size_t>(fill_ / 8));
    for (int i = 0; fill_ > 0; ++i) {
      fill_ -= 8;
      out_[pos_ + i] = static_cast<uint8_t>(acc_ >> fill_);
    }
    pos_ = out_.size();
  }

 private:
  std::vector<uint8_t> &out_;
  size_t pos_;
  uint64_t acc_ = 0;
  int fill_ = 0;
};

class BitReader {
 public:
  static constexpr int kMaxCodeZeros = 24;

  BitReader(const uint8_t *data, size_t size) : data_(data), size_(size) {}

  uint32_t get(int n) {  // 1 <= n <= 32
    if (fill_ < n) refill();
    const uint32_t v = static_cast<uint32_t>(acc_ >> (64 - n));
    acc_ <<= n;
    fill_ -= n;
    return v;
  }
  // One refill covers the whole code: it leaves more than 56 bits, and a valid
  // code has at most 2 kMaxCodeZeros + 1 = 49.
  uint32_t get_ue() {
    if (fill_ < 2 * kMaxCodeZeros + 1) refill();
    if (acc_ == 0) return fail();
    const int zeros = __builtin_clzll(acc_);
    if (zeros > kMaxCodeZeros) return fail();
    const int len = 2 * zeros + 1;
    const uint64_t v = acc_ >> (64 - len);
    acc_ <<= len;
    fill_ -= len;
    return static_cast<uint32_t>(v) - 1u;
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
    if (fill_ > 56) return;
    if (pos_ + 8 <= size_) {
      // Whole-word refill: bits past the bytes counted are the stream's next
      // bits, so OR-ing them in again on the next refill changes nothing.
      uint64_t word;
      std::memcpy(&word, data_ + pos_, 8);
      word = __builtin_bswap64(word);
      acc_ |= word >> fill_;
      const int bytes = (63 - fill_) >> 3;
      pos_ += static_cast<size_t>(bytes);
      fill_ += 8 * bytes;
      return;
    }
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
