#pragma once
// Σ log d over many distances with one log() call: the barrier terms of an interior point.
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace quadnav {

/// Accumulates Σ log d_i as the log of the product of the d_i. Each d is split into its binary
/// exponent and a mantissa in [1, 2), so that the product neither overflows nor underflows
/// however many terms are added; a d that is not a positive normal number is logged on its own
/// (its NaN or −∞ reaches the sum, as with a sum of logs). Equal to Σ log d_i to a few ulps.
class LogSum {
 public:
  void add(double d) {
    const auto bits = std::bit_cast<std::uint64_t>(d);
    const std::uint64_t biased = bits >> 52;  // with the sign bit: ≥ 2048 when d < 0
    if (biased - 1 >= 2046) {                 // zero, subnormal, negative, infinite or NaN
      rest_ += std::log(d);
      return;
    }
    product_ *= std::bit_cast<double>((bits & kMantissa) | kOne);
    exponent_ += static_cast<std::int64_t>(biased) - 1023;
    if (product_ > 0x1p500) {  // (each factor at most doubles it)
      product_ *= 0x1p-500;
      exponent_ += 500;
    }
  }
  /// Σ log d over the terms added (0 for none).
  double value() const {
    return std::log(product_) + static_cast<double>(exponent_) * std::numbers::ln2 + rest_;
  }

 private:
  static constexpr std::uint64_t kMantissa = 0x000FFFFFFFFFFFFFull, kOne = 0x3FF0000000000000ull;
  double product_ = 1.0, rest_ = 0.0;
  std::int64_t exponent_ = 0;
};

}  // namespace quadnav
