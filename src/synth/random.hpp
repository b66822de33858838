#pragma once
// The random numbers of the synth stage (private header). Our own generator and our own mappings to
// uniform and normal variates, not <random>'s distributions: the standard fixes mt19937's bits but not
// how uniform_real_distribution or normal_distribution turn them into numbers, and those differ
// between standard libraries. With these, a seed gives the same dataset with any compiler.
//
// Streams: every random decision of a dataset draws from a generator seeded by a hash of (dataset
// seed, purpose, scene id, image id), never from a shared sequence, so that an image's content does
// not depend on how many images were made before it or on which thread makes it.
#include <array>
#include <cmath>
#include <cstdint>

namespace pose6d::synth::detail {

// SplitMix64's output function (Steele, Lea & Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014; constants from Vigna's public-domain reference code): a bijective 64-bit
// mixer, used to hash stream keys into seeds.
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The seed of one stream: (seed, purpose, a, b) hashed with mix64 in sequence.
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t purpose, std::uint64_t a = 0, std::uint64_t b = 0) {
  std::uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ULL);
  h = mix64(h ^ (purpose + 0x9e3779b97f4a7c15ULL));
  h = mix64(h ^ (a + 0x632be59bd9b4e019ULL));
  h = mix64(h ^ (b + 0x85157af5ULL));
  return h;
}

// Stream purposes (any distinct constants).
enum Purpose : std::uint64_t {
  kPurposeModels = 1,   // primitive sizes
  kPurposeLayout = 2,   // objects on the table (per scene)
  kPurposeCamera = 3,   // camera pose (per image)
  kPurposeSensor = 4,   // sensor noise (per image)
  kPurposeSingle = 5,   // [PointNetGrasp] single-object pose (per image)
  kPurposeRoom = 6,     // the room: table, walls, clutter, objects (per scene)
  kPurposeRoomCamera = 7,  // the room's camera pose (per image)
  kPurposeClutter = 8,     // the clutter layout: objects, distractors (per scene)
  kPurposeDistractors = 9, // the clutter layout's distractor primitives (per dataset)
};

// xoshiro256** 1.0 (Blackman & Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS
// 2021; public-domain reference code), its state filled by SplitMix64 as its authors recommend.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (std::uint64_t& s : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      s = mix64(x);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi) (lo when lo == hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0, by rejection (no modulo bias).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = (~std::uint64_t{0}) - (~std::uint64_t{0}) % n;
    std::uint64_t x = next();
    while (x >= limit) x = next();
    return x % n;
  }
  // Standard normal by the Marsaglia polar method (rejection, then log and sqrt of IEEE functions,
  // which the C++ library computes correctly rounded or nearly so on every platform we build on).
  // For the per-pixel noise, FastNormal below is ten times cheaper.
  double normal() {
    for (;;) {
      const double u = 2.0 * uniform() - 1.0;
      const double v = 2.0 * uniform() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
    }
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

// Standard normal variates from 12 random bits each: the 4096 equally likely quantile segments of
// N(0, 1), each represented by its conditional mean 4096 (phi(q_i) - phi(q_i+1)), all scaled so that
// the variance of the 4096 values is exactly 1. The noise models' standard deviations are what their
// parameters say; the largest value is 3.6 sigma; the step between neighbouring values near 0 is
// 0.0006 sigma, far below any quantisation of the sensors. One table lookup per variate.
class FastNormal {
 public:
  static const FastNormal& instance();
  float operator()(std::uint32_t bits) const { return table_[bits & 4095u]; }

 private:
  FastNormal();
  std::array<float, 4096> table_{};
};

}  // namespace pose6d::synth::detail
