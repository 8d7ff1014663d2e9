#pragma once
// Standard normal samples for image noise, by table: the 2^16 equiprobable quantiles
// z_i = Phi^-1((i + 0.5) / 2^16) indexed by the 16-bit words of a SplitMix64 stream (four
// samples per 64-bit draw). The distribution is the standard normal quantised to 65536
// values of equal probability (|z| <= 4.33; mean 0, variance 1 - 2e-5); a stream is fixed by
// its seed. About 5x as fast as cv::RNG's normal fill (bench_render's BM_Noise*), which
// was most of a rendered frame's post-processing.
#include <array>
#include <cstddef>
#include <cstdint>

namespace stentsew::sim {

class NormalTable {
 public:
  static constexpr std::size_t kSize = 1u << 16;
  static const NormalTable& instance();  // built once (thread-safe)
  float operator[](std::uint16_t i) const { return z_[i]; }

 private:
  NormalTable();
  std::array<float, kSize> z_;
};

// Phi^-1(p) for p in (0, 1), to ~1e-15 (Acklam's rational approximation and one Halley
// step on std::erfc). Precondition: 0 < p < 1.
double normalQuantile(double p);

class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : state_(seed) {}
  float next() {
    if (left_ == 0) {
      word_ = splitMix();
      left_ = 4;
    }
    const auto i = static_cast<std::uint16_t>(word_);
    word_ >>= 16;
    --left_;
    return table_[i];
  }
  // The next four samples, as four next() calls give them (one draw when on a draw's first word).
  void next4(float* out) {
    if (left_ != 0) {
      for (int k = 0; k < 4; ++k) out[k] = next();
      return;
    }
    const std::uint64_t w = splitMix();
    out[0] = table_[static_cast<std::uint16_t>(w)];
    out[1] = table_[static_cast<std::uint16_t>(w >> 16)];
    out[2] = table_[static_cast<std::uint16_t>(w >> 32)];
    out[3] = table_[static_cast<std::uint16_t>(w >> 48)];
  }

 private:
  std::uint64_t splitMix() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  const NormalTable& table_ = NormalTable::instance();
  std::uint64_t state_, word_ = 0;
  int left_ = 0;
};

}  // namespace stentsew::sim
