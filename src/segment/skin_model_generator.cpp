// Build-time generator of libhandtrack's default skin colour model (SkinDetector's table).
//
//   handtrack_skin_model_generator OUTPUT.inc [--prior P]
//
// The model is P(skin | Cr, Cb) on SkinDetector's 64 × 64 chrominance bins, made by Bayes' rule
// from two published colour distributions: the skin and non-skin mixtures of 16 Gaussians with
// diagonal covariances in RGB that Jones & Rehg fitted to ~1 billion hand-labelled pixels of
// web images (M. J. Jones, J. M. Rehg, "Statistical color models with application to skin
// detection", IJCV 46(1):81-96, 2002; the parameters below are their published table). Both
// densities are integrated over every 8-bit RGB colour, each colour falling into the bin of
// its (Cr, Cb) under OpenCV's BGR2YCrCb conversion; then
//     P(skin | c) = P(c | skin) P(skin) / (P(c | skin) P(skin) + P(c | non-skin) P(non-skin) + ε)
// with equal priors by default (how much of a frame is skin depends on the scene, not on the
// colour statistics) and ε = 1e-7 of the total mass, so that chrominances neither model produces
// are not skin. The output is a C++ initialiser list of 4096 floats, index cr_bin * 64 + cb_bin.
// The build runs this program and compiles the result into the library; docs/observation.md
// says how to rerun it by hand.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr int kComponents = 16;
constexpr int kBins = 64;

struct Mixture {
  double mean[3][kComponents];      // R, G, B rows
  double variance[3][kComponents];  // diagonal covariance, R, G, B rows
  double weight[kComponents];
};

// Jones & Rehg (2002), skin mixture.
constexpr Mixture kSkin = {{{73.53, 249.71, 161.68, 186.07, 189.26, 247.00, 150.10, 206.85, 212.78,
                             234.87, 151.19, 120.52, 192.20, 214.29, 99.57, 238.88},
                            {29.94, 233.94, 116.25, 136.62, 98.37, 152.20, 72.66, 171.09, 152.82,
                             175.43, 97.74, 77.55, 119.62, 136.08, 54.33, 203.08},
                            {17.76, 217.49, 96.95, 114.40, 51.18, 90.84, 37.76, 156.34, 120.04,
                             138.94, 74.59, 59.82, 82.32, 87.24, 38.06, 176.91}},
                           {{765.40, 39.94, 291.03, 274.95, 633.18, 65.23, 408.63, 530.08, 160.57,
                             163.80, 425.40, 330.45, 152.76, 204.90, 448.13, 178.38},
                            {121.44, 154.44, 60.48, 64.60, 222.40, 691.53, 200.77, 155.08, 84.52,
                             121.57, 73.56, 70.34, 92.14, 140.17, 90.18, 156.27},
                            {112.80, 396.05, 162.85, 198.27, 250.69, 609.92, 257.57, 572.79, 243.90,
                             279.22, 175.11, 151.82, 259.15, 270.19, 151.29, 404.99}},
                           {0.0294, 0.0331, 0.0654, 0.0756, 0.0554, 0.0314, 0.0454, 0.0469, 0.0956,
                            0.0763, 0.1100, 0.0676, 0.0755, 0.0500, 0.0667, 0.0749}};

// Jones & Rehg (2002), non-skin mixture.
constexpr Mixture kNonSkin = {{{254.37, 9.39, 96.57, 160.44, 74.98, 121.83, 202.18, 193.06, 51.88,
                                30.88, 44.97, 236.02, 207.86, 99.83, 135.06, 135.96},
                               {254.41, 8.09, 96.95, 162.49, 63.23, 60.88, 154.88, 201.93, 57.14,
                                26.84, 85.96, 236.27, 191.20, 148.11, 131.92, 103.89},
                               {253.82, 8.52, 91.53, 159.06, 46.33, 18.31, 91.04, 206.55, 61.55,
                                25.32, 131.95, 230.70, 164.12, 188.17, 123.10, 66.88}},
                              {{2.77, 46.84, 280.69, 355.98, 414.84, 2502.2, 957.42, 562.88, 344.11,
                                222.07, 651.32, 225.03, 494.04, 955.88, 350.35, 806.44},
                               {2.81, 33.59, 156.79, 115.89, 245.95, 1383.5, 1766.9, 190.23, 191.77,
                                118.65, 840.52, 117.29, 237.69, 654.95, 130.3, 642.2},
                               {5.46, 32.48, 436.58, 591.24, 361.27, 237.18, 1582.5, 447.28, 433.4,
                                182.41, 963.67, 331.95, 533.52, 916.7, 388.43, 350.36}},
                              {0.0637, 0.0516, 0.0864, 0.0636, 0.0747, 0.0365, 0.0349, 0.0649,
                               0.0656, 0.1189, 0.0362, 0.0849, 0.0368, 0.0389, 0.0943, 0.0477}};

// Σ over all 8-bit RGB colours of the mixture density, binned by chrominance. The covariances
// are diagonal, so each component's density is a product of three 1-D factors tabulated once.
std::vector<double> binnedMass(const Mixture& m, const std::vector<int>& bin_of_rgb) {
  std::vector<double> factor(static_cast<std::size_t>(3 * kComponents * 256));
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < kComponents; ++k) {
      const double var = m.variance[c][k];
      const double norm = 1.0 / std::sqrt(2.0 * M_PI * var);
      for (int v = 0; v < 256; ++v) {
        const double d = v - m.mean[c][k];
        factor[static_cast<std::size_t>((c * kComponents + k) * 256 + v)] =
            norm * std::exp(-0.5 * d * d / var) * (c == 0 ? m.weight[k] : 1.0);
      }
    }
  }
  std::vector<double> mass(kBins * kBins, 0.0);
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g) {
      double rg[kComponents];
      for (int k = 0; k < kComponents; ++k) {
        rg[k] = factor[static_cast<std::size_t>((0 * kComponents + k) * 256 + r)] *
                factor[static_cast<std::size_t>((1 * kComponents + k) * 256 + g)];
      }
      for (int b = 0; b < 256; ++b) {
        double p = 0.0;
        for (int k = 0; k < kComponents; ++k) {
          p += rg[k] * factor[static_cast<std::size_t>((2 * kComponents + k) * 256 + b)];
        }
        mass[static_cast<std::size_t>(
            bin_of_rgb[static_cast<std::size_t>((r << 16) | (g << 8) | b)])] += p;
      }
    }
  }
  return mass;
}

int toByte(double v) {
  const long q = std::lround(v);
  return q < 0 ? 0 : (q > 255 ? 255 : static_cast<int>(q));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::strcmp(argv[2], "--prior") == 0)) {
    std::fprintf(stderr, "usage: %s OUTPUT.inc [--prior P]\n", argv[0]);
    return 2;
  }
  double prior = 0.5;
  if (argc == 4) {
    char* end = nullptr;
    prior = std::strtod(argv[3], &end);
    if (end == argv[3] || *end != '\0' || !(prior > 0.0 && prior < 1.0)) {
      std::fprintf(stderr, "%s: --prior must be a number in (0, 1), got '%s'\n", argv[0], argv[3]);
      return 2;
    }
  }

  // Chrominance of every RGB colour, as cv::cvtColor(BGR2YCrCb) computes it for 8-bit images:
  // Y = 0.299 R + 0.587 G + 0.114 B, Cr = (R - Y) 0.713 + 128, Cb = (B - Y) 0.564 + 128.
  std::vector<int> bin_of_rgb(1U << 24);
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g) {
      for (int b = 0; b < 256; ++b) {
        const double y = 0.299 * r + 0.587 * g + 0.114 * b;
        const int cr = toByte((r - y) * 0.713 + 128.0);
        const int cb = toByte((b - y) * 0.564 + 128.0);
        bin_of_rgb[static_cast<std::size_t>((r << 16) | (g << 8) | b)] =
            (cr >> 2) * kBins + (cb >> 2);
      }
    }
  }

  std::vector<double> skin = binnedMass(kSkin, bin_of_rgb);
  std::vector<double> non_skin = binnedMass(kNonSkin, bin_of_rgb);
  double skin_total = 0.0, non_skin_total = 0.0;
  for (int i = 0; i < kBins * kBins; ++i) {
    skin_total += skin[static_cast<std::size_t>(i)];
    non_skin_total += non_skin[static_cast<std::size_t>(i)];
  }
  constexpr double kEpsilon = 1e-7;

  FILE* out = std::fopen(argv[1], "w");
  if (out == nullptr) {
    std::fprintf(stderr, "%s: cannot write '%s'\n", argv[0], argv[1]);
    return 1;
  }
  std::fprintf(out,
               "// Generated by handtrack_skin_model_generator (src/segment/"
               "skin_model_generator.cpp)\n// from Jones & Rehg's skin and non-skin mixtures, "
               "prior P(skin) = %.3f. Do not edit.\n",
               prior);
  for (int i = 0; i < kBins * kBins; ++i) {
    const double s = skin[static_cast<std::size_t>(i)] / skin_total * prior;
    const double n = non_skin[static_cast<std::size_t>(i)] / non_skin_total * (1.0 - prior);
    const double p = s / (s + n + kEpsilon);
    std::fprintf(out, "%.6ff,%s", p, (i % 8 == 7) ? "\n" : " ");
  }
  if (std::fclose(out) != 0) {
    std::fprintf(stderr, "%s: error writing '%s'\n", argv[0], argv[1]);
    return 1;
  }
  return 0;
}
