// Umbrella header: includes the whole public API of libhandtrack.
#pragma once

#include <handtrack/camera.hpp>
#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/export.hpp>
#include <handtrack/hand_description.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/hand_segmenter.hpp>
#include <handtrack/io/frame_source.hpp>
#include <handtrack/io/openni2_device.hpp>
#include <handtrack/io/result_writer.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/overlay.hpp>
#include <handtrack/pose_initializer.hpp>
#include <handtrack/primitive.hpp>
#include <handtrack/pso_optimizer.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/skin_detector.hpp>
#include <handtrack/synth/sequence.hpp>
#include <handtrack/track_result.hpp>
#include <handtrack/tracker.hpp>
#include <handtrack/version.hpp>
