# The include graph of src/ and include/handtrack/ follows the layers (docs/architecture.md,
# "Layers"): every #include points down to a lower layer or stays inside its own layer.
#   cmake [-DROOT=<tree>] -P tests/IncludeLayers.cmake
# ROOT (default: the repository this script is in) holds src/ and include/handtrack/; the tests
# of this script run it on the small trees of tests/include_layers/.
#
# It reads every #include of every source and header (.cpp .hpp .h .inl .inc) of src/ and
# include/handtrack/, quoted ("render/prepare.hpp", relative to src/ or to the including file)
# and <handtrack/...> (other <...> includes are the standard library and third parties), and
# fails, naming file:line, the include and both layers, when
#  - an include points up (to a layer of a higher rank);
#  - an include points sideways into another layer of the same rank: layers of one rank are
#    siblings that stay independent of each other (the renderer backends, the outer layers);
#  - the shared part of the renderer (src/render/) includes a backend's private header
#    (src/render/cpu|gl|reference/...), whatever the ranks say;
#  - a file, or the file an include names, is not placed by the table below: a new folder of
#    src/ or a new public header must get a row (and docs/architecture.md its place).
cmake_minimum_required(VERSION 3.25)

if(NOT DEFINED ROOT)
  get_filename_component(ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
endif()

# The table: each folder of src/ (the files directly in it; a sub-folder needs a row of its own)
# and each public header, with its layer's rank (lower = lower in the stack) and name. A file
# may include files of its own layer and of any layer of a lower rank. Files generated at build
# time are placed too: include/handtrack/{export,version}.hpp (generated into the build's
# include/), generated/<name> for a quoted include found only in the build (src/'s generated/).
set(layer_table
  # path                                      rank  layer
  src/core                                    0     core
  include/handtrack/errors.hpp                0     core
  include/handtrack/export.hpp                0     core
  include/handtrack/version.hpp               0     core
  include/handtrack/camera.hpp                0     core
  include/handtrack/observation.hpp           0     core
  src/model                                   1     model
  include/handtrack/hand_pose.hpp             1     model
  include/handtrack/hand_description.hpp      1     model
  include/handtrack/primitive.hpp             1     model
  include/handtrack/hand_model.hpp            1     model
  src/render                                  2     render
  include/handtrack/renderer.hpp              2     render
  src/segment                                 2     segment
  include/handtrack/skin_detector.hpp         2     segment
  include/handtrack/observation_builder.hpp   2     segment
  include/handtrack/hand_segmenter.hpp        2     segment
  generated/default_skin_model.inc            2     segment
  src/render/cpu                              3     render/cpu
  src/render/gl                               3     render/gl
  src/render/reference                        3     render/reference
  src/render/factory                          4     render/factory
  src/solve                                   5     solve
  include/handtrack/objective.hpp             5     solve
  include/handtrack/pso_optimizer.hpp         5     solve
  src/track                                   6     track
  include/handtrack/track_result.hpp          6     track
  include/handtrack/pose_initializer.hpp      6     track
  include/handtrack/tracker.hpp               6     track
  include/handtrack/shape_calibrator.hpp      6     track
  src/io                                      7     io
  include/handtrack/io/frame_source.hpp       7     io
  include/handtrack/io/result_writer.hpp      7     io
  include/handtrack/io/openni2_device.hpp     7     io
  src/viz                                     7     viz
  include/handtrack/overlay.hpp               7     viz
  src/synth                                   7     synth
  include/handtrack/synth/scene.hpp           7     synth
  include/handtrack/synth/sequence.hpp        7     synth
  src/eval                                    7     eval
  include/handtrack/eval/metrics.hpp          7     eval
  include/handtrack/handtrack.hpp             8     api
)

list(LENGTH layer_table table_length)
math(EXPR last "${table_length} - 1")
foreach(i RANGE 0 ${last} 3)
  math(EXPR r "${i} + 1")
  math(EXPR l "${i} + 2")
  list(GET layer_table ${i} path)
  list(GET layer_table ${r} rank)
  list(GET layer_table ${l} layer)
  if(DEFINED "layer_of_${path}")
    message(FATAL_ERROR "tests/IncludeLayers.cmake: ${path} has two rows in the layer table")
  endif()
  set("layer_of_${path}" "${layer}")
  set("rank_of_${path}" "${rank}")
endforeach()

# The table's key of a path relative to ROOT (a file of src/ is placed by its folder), or "" when
# the table does not place it.
function(place path out_key)
  if(path MATCHES "^src/")
    get_filename_component(key "${path}" DIRECTORY)
  else()
    set(key "${path}")
  endif()
  if(NOT DEFINED "layer_of_${key}")
    set(key "")
  endif()
  set(${out_key} "${key}" PARENT_SCOPE)
endfunction()

set(problems "")
macro(problem text)
  list(APPEND problems "${text}")
  message(NOTICE "${text}")
endmacro()

file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE "${ROOT}"
  "${ROOT}/src/*" "${ROOT}/include/handtrack/*")
list(FILTER files INCLUDE REGEX "\\.(cpp|hpp|h|inl|inc)$")
list(SORT files)
if(NOT files)
  message(FATAL_ERROR "tests/IncludeLayers.cmake: no sources under ${ROOT}/src or ${ROOT}/include/handtrack")
endif()

foreach(file ${files})
  place("${file}" from)
  if(from STREQUAL "")
    problem("${file}: not placed by the layer table of tests/IncludeLayers.cmake (give its folder or header a row, and docs/architecture.md its place)")
    continue()
  endif()
  set(from_layer "${layer_of_${from}}")
  set(from_rank "${rank_of_${from}}")
  get_filename_component(file_dir "${file}" DIRECTORY)

  # The file's lines, numbered ("\", ";", "[" and "]" would split or join CMake list items).
  file(READ "${ROOT}/${file}" text)
  string(REPLACE "\\" "<backslash>" text "${text}")
  string(REPLACE ";" "<semicolon>" text "${text}")
  string(REPLACE "[" "<bracket>" text "${text}")
  string(REPLACE "]" "<bracket>" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(number 0)
  foreach(line IN LISTS lines)
    math(EXPR number "${number} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"]+)[>\"]")
      continue()
    endif()
    set(delimiter "${CMAKE_MATCH_1}")
    set(name "${CMAKE_MATCH_2}")
    if(delimiter STREQUAL "<")
      if(NOT name MATCHES "^handtrack/")
        continue()  # the standard library, Eigen, OpenCV, EGL, ...
      endif()
      set(target "include/${name}")
      set(shown "<${name}>")
    else()
      set(shown "\"${name}\"")
      if(EXISTS "${ROOT}/src/${name}" AND NOT IS_DIRECTORY "${ROOT}/src/${name}")
        set(target "src/${name}")
      elseif(EXISTS "${ROOT}/${file_dir}/${name}" AND NOT IS_DIRECTORY "${ROOT}/${file_dir}/${name}")
        get_filename_component(absolute "${ROOT}/${file_dir}/${name}" ABSOLUTE)
        file(RELATIVE_PATH target "${ROOT}" "${absolute}")
      else()
        set(target "generated/${name}")
      endif()
    endif()
    place("${target}" to)
    if(to STREQUAL "")
      problem("${file}:${number}: includes ${shown}, which is neither a file of src/ or include/handtrack/ that the layer table places nor a generated file it names")
      continue()
    endif()
    set(to_layer "${layer_of_${to}}")
    set(to_rank "${rank_of_${to}}")
    set(layers "from layer ${from_layer} (rank ${from_rank}) to layer ${to_layer} (rank ${to_rank})")
    if(from_layer STREQUAL "render" AND to_layer MATCHES "^render/(cpu|gl|reference)$")
      problem("${file}:${number}: includes ${shown}, ${layers}: the shared render part must not include a backend's private header")
    elseif(to_layer STREQUAL from_layer OR to_rank LESS from_rank)
      # down, or within the layer
    elseif(to_rank EQUAL from_rank)
      problem("${file}:${number}: includes ${shown}, ${layers}: sibling layers of one rank stay independent")
    else()
      problem("${file}:${number}: includes ${shown}, ${layers}: an include must not point up")
    endif()
  endforeach()
endforeach()

list(LENGTH files checked)
list(LENGTH problems count)
if(count GREATER 0)
  message(FATAL_ERROR "${count} include layer problem(s) in ${ROOT} (the layers and the table: docs/architecture.md, tests/IncludeLayers.cmake)")
endif()
message(STATUS "include layers: ${checked} files of ${ROOT}/src and ${ROOT}/include/handtrack follow the layers")
