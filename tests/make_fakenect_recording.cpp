// make_fakenect_recording DIR FRAMES INTERVAL_S: writes the first FRAMES frames of the built-in
// synthetic sequence (rendered with a Kinect v1 colour camera, fx = fy = 525) as a recording
// that libfreenect's replay library (fakenect) plays, for the handtrack_live_freenect test.
//
// The layout is fakenect-record's (libfreenect fakenect/record.c, read by fakenect/fakenect.c):
//   DIR/INDEX.txt                 one file name per line, in playback order
//   DIR/r-<time>-<stamp>.ppm      "P6 640 480 255\n" + 640×480 RGB bytes
//   DIR/d-<time>-<stamp>.pgm      "P5 640 480 65535\n" + 640×480 uint16 raw 11-bit disparity,
//                                 host byte order (a memory dump, not big-endian PGM)
// <time> is the recording clock in seconds ("%f"): fakenect sleeps between lines as the
// recording did, so frames INTERVAL_S apart play INTERVAL_S apart; <stamp> the sensor's
// timestamp. Depth in mm becomes raw disparity by inverting the formula the program uses
// (OpenKinect wiki, Burrus: 1/z[m] = 3.3309495161 − 0.0030711016·raw); 2047 = no reading.
//
// Also writes DIR/truth.txt: "frame x y z" of the ground-truth hand position (mm) per frame.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <handtrack/handtrack.hpp>

namespace {

std::uint16_t mmToRawDisparity(float mm) {
  if (mm <= 0.0F) return 2047;
  const double raw = (3.3309495161 - 1000.0 / static_cast<double>(mm)) / 0.0030711016;
  return static_cast<std::uint16_t>(std::lround(std::fmin(std::fmax(raw, 0.0), 2046.0)));
}

void writeFile(const std::filesystem::path& path, const std::string& header, const void* data,
               std::size_t bytes) {
  std::ofstream out(path, std::ios::binary);
  out << header;
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!out) throw handtrack::RuntimeError("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: make_fakenect_recording DIR FRAMES INTERVAL_S\n";
    return 2;
  }
  try {
    namespace fs = std::filesystem;
    const fs::path dir = argv[1];
    const int frames = std::stoi(argv[2]);
    const double interval = std::stod(argv[3]);
    fs::remove_all(dir);
    fs::create_directories(dir);

    const handtrack::HandModel model;
    auto renderer = handtrack::createRenderer();
    handtrack::synth::SequenceOptions so;  // 360 frames: the first ones hold the hand still
    so.camera = {525.0, 525.0, 319.5, 239.5, 640, 480};
    handtrack::synth::SyntheticSequence sequence(model, *renderer, so);

    std::ofstream index(dir / "INDEX.txt"), truth(dir / "truth.txt");
    handtrack::synth::SyntheticFrame frame;
    std::vector<std::uint8_t> rgb(640 * 480 * 3);
    std::vector<std::uint16_t> raw(640 * 480);
    for (int i = 0; i < frames; ++i) {
      sequence.frame(i, frame);
      for (std::size_t p = 0; p < raw.size(); ++p) {
        for (int c = 0; c < 3; ++c) rgb[3 * p + c] = frame.color_bgr[3 * p + 2 - c];  // BGR → RGB
        raw[p] = mmToRawDisparity(frame.observation.depth[p]);
      }
      // Playback starts at a non-zero time (fakenect treats 0 as "no previous frame").
      char time[64];
      std::snprintf(time, sizeof time, "%f-%u", 1.0 + i * interval, 1000000U * (i + 1));
      const std::string r = std::string("r-") + time + ".ppm",
                        d = std::string("d-") + time + ".pgm";
      writeFile(dir / r, "P6 640 480 255\n", rgb.data(), rgb.size());
      writeFile(dir / d, "P5 640 480 65535\n", raw.data(), raw.size() * sizeof(std::uint16_t));
      index << r << "\n" << d << "\n";
      const Eigen::Vector3d x = frame.truth.position();
      truth << i << " " << x.x() << " " << x.y() << " " << x.z() << "\n";
    }
    index.close();
    truth.close();
    if (!index || !truth) throw handtrack::RuntimeError("cannot write " + dir.string());
  } catch (const std::exception& e) {
    std::cerr << "make_fakenect_recording: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
