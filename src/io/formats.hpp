// Internal: the reader, detection and writer of each recording format, which the reader
// registry (readers.hpp, readers.cpp) lists.
#pragma once

#include <memory>
#include <string>

#include <handtrack/camera.hpp>
#include <handtrack/io/frame_source.hpp>

namespace handtrack::io::detail {

/// Whether an existing directory holds each layout (detectFrameFormat(); the file comment of
/// frame_source.hpp says what each looks for). RuntimeError when it cannot be listed.
bool isTumFolder(const std::string& directory);
bool isPairsFolder(const std::string& directory);
bool isNyuFolder(const std::string& directory);

/// Whether `directory` holds a file named <prefix>...<suffix>; RuntimeError when it cannot be
/// listed.
bool hasFileStartingWith(const std::string& directory, const std::string& prefix,
                         const std::string& suffix);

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
