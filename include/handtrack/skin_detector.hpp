// SkinDetector: per-pixel skin colour classification after Argyros & Lourakis (ECCV 2004), the
// method the paper (Sec. 2.1) uses: a Bayesian classifier of P(skin | c) over a quantised
// chrominance c = (Cr, Cb) of YCrCb (luminance is dropped, so the decision does not depend on
// brightness), followed by hysteresis: pixels with P >= high seed skin regions, and pixels
// with P >= low join a region they touch (8-connected).
//
// The table is kBins × kBins probabilities over (Cr, Cb) quantised in steps of 256 / kBins.
// The default model ships inside the library; docs/observation.md says how it is made and how
// to rebuild it (it is computed at build time from Jones & Rehg's published skin and non-skin
// colour mixtures). train() fits one from a user's labelled frames; save() / load() keep it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <handtrack/export.hpp>

namespace handtrack {

/// The hysteresis thresholds on P(skin | c).
struct HANDTRACK_EXPORT SkinThresholds {
  double high = 0.5;  ///< P >= high seeds a skin region (Argyros & Lourakis: T_max)
  double low = 0.15;  ///< P >= low joins a region it touches (T_min); low <= high
  /// Throws InvalidArgument unless 0 <= low <= high <= 1.
  void validate() const;
};

struct HANDTRACK_EXPORT SkinTrainOptions {
  /// Pseudo-count added to every bin of both histograms (Laplace smoothing), >= 0.
  double smoothing = 0.5;
  /// σ of a Gaussian blur of the histograms, in bins (0 = none), so that chrominances between
  /// the trained ones are not classified by noise.
  double blur_bins = 1.0;
  /// The prior P(skin), < 1; <= 0 takes it from the training data (skin pixels / all pixels).
  double prior = 0.0;

  /// Throws InvalidArgument naming the field unless smoothing and blur_bins are finite and
  /// >= 0 and prior is finite and < 1.
  void validate() const;
};

/// Threads: immutable after construction (a lookup table); its const members may be called
/// concurrently on one detector, writing only the caller's images.
class HANDTRACK_EXPORT SkinDetector {
 public:
  static constexpr int kBins = 64;  ///< bins per chrominance axis
  static constexpr int kShift = 2;  ///< 256 / kBins = 1 << kShift

  /// The default model (see the header comment).
  SkinDetector();

  /// A model from a table of kBins × kBins probabilities, index [cr_bin * kBins + cb_bin].
  /// Throws InvalidArgument for a wrong size or a value outside [0, 1] or non-finite.
  explicit SkinDetector(std::vector<float> table);

  /// Fits P(skin | c) from colour images (8UC3 BGR) and masks (8UC1, non-zero = skin) of the
  /// same sizes, by Bayes' rule on chrominance histograms. Throws InvalidArgument naming the
  /// image index for empty images, wrong types, mismatched sizes, or no skin / no non-skin
  /// pixel at all, and when options.validate() fails.
  static SkinDetector train(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& masks,
                            const SkinTrainOptions& options = {});

  /// Writes / reads the model as JSON ({"format": "handtrack-skin-model", "version": 1,
  /// "bins": 64, "table": [...]}). save() throws RuntimeError when the file cannot be written;
  /// load() throws RuntimeError for a missing or unreadable file and InvalidArgument (naming the
  /// file) for malformed contents.
  void save(const std::string& path) const;
  static SkinDetector load(const std::string& path);

  /// P(skin | Cr, Cb) of one chrominance.
  float probability(std::uint8_t cr, std::uint8_t cb) const {
    return table_[(static_cast<std::size_t>(cr >> kShift) << 6) | (cb >> kShift)];
  }
  /// P(skin | c) of one BGR colour.
  float probabilityOfBgr(std::uint8_t b, std::uint8_t g, std::uint8_t r) const;

  /// The table, index [cr_bin * kBins + cb_bin].
  const std::vector<float>& table() const { return table_; }

  /// Per-pixel P(skin | c) of an 8UC3 BGR image, quantised to 8UC1 (255 = 1). Throws
  /// InvalidArgument for an empty image or a wrong type.
  void probabilityMap(const cv::Mat& bgr, cv::Mat& probability_out) const;

  /// The hysteresis classification of an 8UC3 BGR image: mask_out 8UC1, 1 = skin, 0 = not.
  /// Throws InvalidArgument for an empty image, a wrong type or invalid thresholds.
  void detect(const cv::Mat& bgr, cv::Mat& mask_out, const SkinThresholds& thresholds = {}) const;

  /// The hysteresis classes of an 8UC3 BGR image, the step before detect()'s connected
  /// components: classes_out 8UC1, per pixel 0 (P < low), 1 (low <= P < high) or 2 (P >= high;
  /// a bin of P = 0 is always 0). A segmenter that grows its own regions from the seeds (the
  /// skin method of HandSegmenter does) starts from it. Throws InvalidArgument for an empty
  /// image, a wrong type or invalid thresholds.
  void classify(const cv::Mat& bgr, const SkinThresholds& thresholds, cv::Mat& classes_out) const;

 private:
  std::vector<float> table_;
};

}  // namespace handtrack
