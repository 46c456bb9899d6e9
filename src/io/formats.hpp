// Internal: the reader and writer of each recording format, which openFrameSource() and
// openFrameWriter() (frame_source.cpp) choose from.
#pragma once

#include <memory>
#include <string>

#include <handtrack/camera.hpp>
#include <handtrack/io/frame_source.hpp>

namespace handtrack::io::detail {

/// Readers of each format (path and options already validated for existence / by validate()).
std::unique_ptr<FrameSource> openTumSource(const std::string& directory,
                                           const FrameSourceOptions& options);
std::unique_ptr<FrameSource> openPairsSource(const std::string& directory,
                                             const FrameSourceOptions& options);
std::unique_ptr<FrameSource> openNyuSource(const std::string& directory,
                                           const FrameSourceOptions& options);
/// Only defined when built with OpenNI2 (HANDTRACK_HAVE_OPENNI2).
std::unique_ptr<FrameSource> openOniSource(const std::string& file,
                                           const FrameSourceOptions& options);

/// Writers of each format (camera and options already validated; directory created and empty).
std::unique_ptr<FrameWriter> openTumWriter(const std::string& directory,
                                           const CameraIntrinsics& camera);
std::unique_ptr<FrameWriter> openPairsWriter(const std::string& directory,
                                             const CameraIntrinsics& camera,
                                             const FrameWriterOptions& options);

}  // namespace handtrack::io::detail
