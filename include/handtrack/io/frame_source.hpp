// RGB-D frame sources and writers: read colour + registered depth + intrinsics from recorded
// datasets, frame by frame, and record any source in a replayable layout.
//
// Every source hands out the same RgbdFrame: colour as 8-bit BGR, depth as 32-bit float
// millimetres (0 = no reading) registered to the colour image, both of the camera's size.
//
// Depth-only recordings (sensors and datasets without colour) are read by every format: an
// image-pair folder without color_* files, a TUM folder without rgb.txt, NYU frames without
// rgb_K_* files, an .oni without a colour stream. Their frames have an EMPTY RgbdFrame::color
// (and color_path ""); the intrinsics are then the depth camera's (the depth stream's, the
// folder's intrinsics.json or the format's defaults, as below). A recording is depth-only for
// all its frames or for none: a folder with colour for some frames but not others is an
// InvalidArgument naming the first frame without its colour file.
//
// Formats (FrameFormat):
//
//  kTum    The TUM RGB-D benchmark layout (https://cvg.cit.tum.de/data/datasets/rgbd-dataset):
//            DIR/rgb.txt, DIR/depth.txt   index files: "# comment" lines and "timestamp path"
//                                         lines, timestamps in seconds strictly increasing,
//                                         paths relative to DIR (e.g. rgb/1305031102.175304.png)
//            colour: 8-bit 3-channel PNG; depth: 16-bit 1-channel PNG, value / depth_per_metre
//                                         metres (5000 by default, TumOptions)
//          Each depth image is paired with the colour image nearest in time, as TUM's
//          associate.py does: candidate pairs differ by less than
//          TumOptions::max_time_difference_s, taken greedily by increasing difference, each image
//          used at most once; frames come in order of depth timestamps, and a frame's timestamp is
//          its depth image's. Without rgb.txt the folder is depth-only: every image of depth.txt is
//          a frame. Intrinsics: DIR/intrinsics.json when it exists (as this library's TUM writer
//          leaves it), else the ROS default the TUM site gives for its data: fx = fy = 525, cx =
//          319.5, cy = 239.5, 640 × 480.
//
//  kPairs  This library's own folder of image pairs:
//            DIR/intrinsics.json     {"width", "height", "fx", "fy", "cx", "cy", "depth_unit_mm"}
//                                    (see readIntrinsicsJson; Open3D's PinholeCameraIntrinsic
//                                    JSON is read too, with depth_unit_mm = 1)
//            DIR/color_NNNNNN.png    8-bit 3-channel colour, NNNNNN = frame number (any number
//                                    of digits; the writer uses 6, from 000000)
//            DIR/depth_NNNNNN.png    16-bit 1-channel depth, value × depth_unit_mm millimetres,
//            or DIR/depth_NNNNNN.tiff  32-bit float 1-channel depth, value × depth_unit_mm mm
//                                    (finite and >= 0), never both for one frame
//            DIR/frames.txt          optional: "# comment" lines and "NNNNNN timestamp_s" lines,
//                                    one per frame, timestamps strictly increasing
//          Frames come in increasing frame number (gaps allowed); without frames.txt a frame's
//          timestamp is index / PairsOptions::fps. Without color_* files the folder is depth-only:
//          its depth_NNNNNN files are the frames. Without color_* and depth_* files, a plain folder
//          of numbered depth images DIR/N.png (16-bit) or DIR/N.tiff (float), as many depth cameras
//          and datasets write them, is depth-only too (frame number N, increasing; frames.txt
//          as above); its intrinsics.json is optional when FrameSourceOptions gives the camera
//          or an intrinsics_path, and without either opening it is an InvalidArgument saying so.
//          Depth unit: the depth_unit_mm of FrameSourceOptions::intrinsics_path when that file
//          states one, else that of DIR/intrinsics.json, else 1 mm.
//
//  kNyu    The NYU hand pose dataset (Tompson et al., 2014) frames of one of its three Kinects:
//            DIR/rgb_K_NNNNNNN.png   8-bit colour, K = 1, 2, 3 (NyuOptions::kinect)
//            DIR/depth_K_NNNNNNN.png depth in mm packed in an 8-bit 3-channel PNG as
//                                    (green << 8) | blue
//          Frames in increasing frame number; timestamps index / NyuOptions::fps; intrinsics fx =
//          588.03, fy = 587.07, cx = 320, cy = 240, 640 × 480 (the dataset's own). Without rgb_K_*
//          files the folder is depth-only: its depth_K_* files are the frames.
//
//  kOni    An OpenNI2 recording (.oni file of a Kinect v1, Xtion or PrimeSense camera), read
//          frame by frame through OpenNI2's playback control; available only when libhandtrack
//          was built with OpenNI2 (formatAvailable). Depth frames are read as recorded: registered
//          to colour when registration was on while recording (OpenNI2's file player cannot tell,
//          and says so in description(); a player that can register is asked to). Record with
//          registration on (handtrack_live_openni2 --record does). Intrinsics from the colour
//          stream's fields of view (fx = width / (2 tan(hfov / 2))), timestamps from the depth
//          stream's clock. A recording without a colour stream is depth-only; its intrinsics
//          then come from the depth stream's fields of view.
//
// Intrinsics: FrameSourceOptions::camera, else FrameSourceOptions::intrinsics_path, else the
// format's own as above. They must match every frame's image size. Depth units are the
// format's (TUM: TumOptions::depth_per_metre, NYU and .oni: as stored), except for image-pair
// folders, where an intrinsics_path file's depth_unit_mm applies when it states one.
//
// Each format is one reader in src/io/ and one row of its reader registry (src/io/readers.cpp:
// name, how a path is detected, how it is opened); docs/architecture.md shows how to add one.
//
// Errors: InvalidArgument for bad data or arguments (undecodable or truncated images, wrong
// image types or sizes, bad depth values, malformed index files, bad intrinsics), RuntimeError
// for files that are missing or cannot be read or written and for a missing OpenNI2. Every
// message names the file, and for a frame its index. docs/errors.md lists the cases.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>

namespace handtrack::io {

/// One registered colour + depth frame.
struct RgbdFrame {
  std::int64_t index = 0;    ///< 0-based position in the source
  double timestamp_s = 0.0;  ///< seconds, the source's clock (index / fps where it has none)
  cv::Mat color;             ///< CV_8UC3, BGR; EMPTY for a depth-only recording (file comment)
  cv::Mat depth;             ///< CV_32FC1, millimetres, 0 = no reading; registered to color
  CameraIntrinsics camera;   ///< intrinsics of both images (their size is camera's)
  std::string color_path;    ///< file the colour image came from ("" when not from a file or
                             ///< depth-only)
  std::string depth_path;    ///< file the depth image came from ("" when not from a file)
};

/// The dataset layouts read (all) and written (kTum, kPairs); see the file comment.
enum class FrameFormat { kTum, kPairs, kNyu, kOni };

/// Every format of the reader registry, in FrameFormat's order, whether this build can read it
/// or not (formatAvailable). The reader conformance tests run over it.
HANDTRACK_EXPORT std::vector<FrameFormat> registeredFrameFormats();

/// "tum", "pairs", "nyu" or "oni"; InvalidArgument listing the valid names otherwise.
HANDTRACK_EXPORT FrameFormat parseFrameFormat(const std::string& name);

/// The name parseFrameFormat accepts for `format`.
HANDTRACK_EXPORT std::string formatName(FrameFormat format);

/// Guesses the format of `path`: a file ending in .oni → kOni; a directory with depth.txt (and
/// rgb.txt, or none: depth-only) → kTum; with intrinsics.json and color_* or depth_<number>
/// files, or with numbered depth images <number>.png / .tiff → kPairs; with rgb_1_*.png or
/// depth_1_*.png files → kNyu. RuntimeError when `path` does not exist; InvalidArgument saying what
/// was looked for when nothing or more than one format matches.
HANDTRACK_EXPORT FrameFormat detectFrameFormat(const std::string& path);

/// Whether this build can read `format` (kOni needs OpenNI2 at build time; the others always).
HANDTRACK_EXPORT bool formatAvailable(FrameFormat format);

/// kTum's options.
struct HANDTRACK_EXPORT TumOptions {
  /// Depth PNG values per metre (TUM's data: 5000, i.e. 0.2 mm per unit).
  double depth_per_metre = 5000.0;
  /// The largest colour/depth timestamp difference that pairs them, seconds (strict).
  double max_time_difference_s = 0.02;

  /// InvalidArgument naming the field unless both are finite and > 0.
  void validate() const;
};

/// kPairs' options.
struct HANDTRACK_EXPORT PairsOptions {
  /// Frames per second giving timestamps index / fps for a folder without frames.txt.
  double fps = 30.0;

  /// InvalidArgument naming the field unless fps is finite and > 0.
  void validate() const;
};

/// kNyu's options.
struct HANDTRACK_EXPORT NyuOptions {
  /// Which of the dataset's three Kinects to read (1 = frontal, 2, 3).
  int kinect = 1;
  /// Frames per second giving timestamps index / fps (the dataset has no clock).
  double fps = 30.0;

  /// InvalidArgument naming the field unless kinect is 1, 2 or 3 and fps is finite and > 0.
  void validate() const;
};

/// kOni's options.
struct HANDTRACK_EXPORT OniOptions {
  /// How long next() waits for OpenNI2's player to deliver a recorded frame, milliseconds (it
  /// reads from the file at once; only a cut-short or corrupt recording makes it wait).
  int frame_timeout_ms = 2000;

  /// InvalidArgument naming the field unless frame_timeout_ms is in [1, 600000].
  void validate() const;
};

/// How a source is read: what every format shares, then each format's own options (only the
/// struct of the format opened is used).
struct HANDTRACK_EXPORT FrameSourceOptions {
  /// Intrinsics to use instead of the source's own (at most one of camera, intrinsics_path).
  std::optional<CameraIntrinsics> camera;
  /// An intrinsics JSON (readIntrinsicsJson) to use instead of the source's own; "" = none.
  /// Its camera is used; its depth_unit_mm too for image-pair folders (kPairs, when the file
  /// states one: e.g. a folder of numbered depth images without intrinsics.json), while for
  /// the other formats depth units stay the format's.
  std::string intrinsics_path;

  TumOptions tum;      ///< kTum
  PairsOptions pairs;  ///< kPairs
  NyuOptions nyu;      ///< kNyu
  OniOptions oni;      ///< kOni

  /// InvalidArgument naming the field unless camera is valid, camera and intrinsics_path are
  /// not both set, and every format's options validate() (each names its struct and field, e.g.
  /// "TumOptions: depth_per_metre must be finite and > 0, got -1").
  void validate() const;
};

/// A sequence of RGB-D frames read one at a time. Not thread-safe; move-only through its owner.
/// Threads: one thread at a time per source; distinct file-based sources may be used concurrently
/// (.oni sources share OpenNI2's process-wide runtime, which is not tested concurrently).
class HANDTRACK_EXPORT FrameSource {
 public:
  virtual ~FrameSource();
  FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  /// Reads the next frame into `frame` (its images are newly allocated, never shared with an
  /// earlier frame); false, leaving `frame` unchanged, when the source has no more frames.
  /// Throws as described in the file comment when the frame's data is bad; the source then
  /// moves past that frame, so a caller may log the error and call next() again.
  virtual bool next(RgbdFrame& frame) = 0;
  /// What is being read, e.g. "TUM RGB-D folder /data/fr1_desk (573 frames)".
  virtual std::string description() const = 0;
  /// Number of frames, when the source knows it.
  virtual std::optional<std::int64_t> size() const = 0;
  /// The format read.
  virtual FrameFormat format() const = 0;
};

/// Opens `path` (a directory, or an .oni file) as `format`. Throws as described in the file
/// comment when the path, index files or intrinsics are missing or bad (image files are checked
/// when read), InvalidArgument when options.validate() fails, RuntimeError for kOni in a build
/// without OpenNI2.
HANDTRACK_EXPORT std::unique_ptr<FrameSource> openFrameSource(
    const std::string& path, FrameFormat format, const FrameSourceOptions& options = {});

/// How frames are written.
struct HANDTRACK_EXPORT FrameWriterOptions {
  /// kPairs: millimetres per depth PNG unit (written to intrinsics.json). kTum always writes
  /// TUM's 5000 units per metre (0.2 mm).
  double depth_unit_mm = 1.0;

  /// InvalidArgument unless depth_unit_mm is finite and > 0.
  void validate() const;
};

/// Records frames in a layout a FrameSource reads back: the same colour images, depth rounded to
/// the format's unit, the same timestamps (written in the shortest decimal form that reads back
/// exactly) and intrinsics. Not thread-safe.
/// Threads: one thread at a time per writer; distinct writers (to distinct folders) may be used
/// concurrently.
class HANDTRACK_EXPORT FrameWriter {
 public:
  virtual ~FrameWriter();
  FrameWriter() = default;
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// Writes one frame. An empty color makes a depth-only frame (kPairs: no color_N.png; kTum: no
  /// rgb/ image or rgb.txt line), which replays as a depth-only recording; the first frame
  /// decides, and a later frame with (or without) colour against it is an InvalidArgument.
  /// InvalidArgument (naming the frame index) unless color is empty or CV_8UC3 and
  /// depth CV_32FC1 of the writer's camera size, depth is finite, >= 0 and representable in the
  /// format's 16-bit unit, and the timestamp is finite and greater than the previous frame's;
  /// RuntimeError when a file cannot be written; InvalidArgument after close().
  virtual void write(const RgbdFrame& frame) = 0;
  /// Flushes and closes the index files; RuntimeError if that fails. Idempotent. The
  /// destructor calls it too but cannot report failures: call it to know the files are whole.
  virtual void close() = 0;
};

/// Creates `directory` (it must not exist or be empty) and a writer of `format` (kTum or kPairs;
/// InvalidArgument otherwise) for frames of `camera` (validated). A TUM folder gets rgb/, depth/,
/// rgb.txt, depth.txt and an intrinsics.json (rgb/ and rgb.txt not when depth-only); a pairs folder
/// the files of the file comment, with frames numbered from 0 in the order written and frames.txt
/// holding their timestamps. RuntimeError when the directory or its files cannot be created.
HANDTRACK_EXPORT std::unique_ptr<FrameWriter> openFrameWriter(
    const std::string& directory, FrameFormat format, const CameraIntrinsics& camera,
    const FrameWriterOptions& options = {});

/// Reads an intrinsics JSON: this library's {"width", "height", "fx", "fy", "cx", "cy",
/// "depth_unit_mm"} (depth_unit_mm optional, 1 when absent) or Open3D's PinholeCameraIntrinsic
/// {"width", "height", "intrinsic_matrix": [fx, 0, 0, 0, fy, 0, cx, cy, 1]} (column-major, no
/// skew; depth unit 1 mm, Open3D's default depth scale of 1000 per metre). Stores the depth unit
/// in *depth_unit_mm when given. RuntimeError when the file cannot be read; InvalidArgument naming
/// the file and field when it is not such JSON or the values are not valid intrinsics.
HANDTRACK_EXPORT CameraIntrinsics readIntrinsicsJson(const std::string& path,
                                                     double* depth_unit_mm = nullptr);

/// Writes `camera` and `depth_unit_mm` in this library's intrinsics JSON format. InvalidArgument
/// for invalid intrinsics or a depth unit that is not finite and > 0; RuntimeError when the file
/// cannot be written.
HANDTRACK_EXPORT void writeIntrinsicsJson(const std::string& path, const CameraIntrinsics& camera,
                                          double depth_unit_mm);

}  // namespace handtrack::io
