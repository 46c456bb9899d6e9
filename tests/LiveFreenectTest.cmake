# Runs handtrack_live_freenect under fakenect (libfreenect's replay library) on a recording that
# make_fakenect_recording writes from the synthetic sequence, and checks what it wrote:
# track.jsonl has one record per frame that parses, the first frame initialises and the others
# track, the hand is where the recording put it; the overlays and the --record folder exist.
# Inputs: -DFAKENECT= (the fakenect wrapper script) -DPROGRAM= -DMAKE_RECORDING= -DOUT=
# -DDEPTH_ONLY=ON: run with --depth-only --segmentation depth (no video stream) and expect a
# depth-only --record folder (no colour images).
set(frames 8)
# More frames than tracked, 0.3 s apart (fakenect plays them at the recorded pace): the program
# tracks the newest frame and drops those that arrive while it works (the first frame's
# initialisation takes longest), so some slack keeps the test independent of the machine's speed.
set(recorded 64)
set(interval 0.3)

if(NOT FAKENECT OR NOT EXISTS "${FAKENECT}")
  message("SKIPPED: fakenect (libfreenect's replay, Debian package libfreenect-bin) is not installed")
  return()
endif()

file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${MAKE_RECORDING}" "${OUT}/recording" ${recorded} ${interval}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make_fakenect_recording failed (${rc}): ${err}")
endif()

set(ENV{FAKENECT_LOOP} 0)  # newer fakenect loops a recording by default; 0.5 never does
set(extra)
set(colour_files frames/color_000000.png frames/color_000007.png)
if(DEPTH_ONLY)
  set(extra --depth-only --segmentation depth)
  set(colour_files)
endif()
string(TIMESTAMP t0 "%s")
execute_process(
  COMMAND "${FAKENECT}" "${OUT}/recording" "${PROGRAM}" --headless --frames ${frames}
          --particles 16 --generations 6 --threads 2 --output "${OUT}/result" --overlay
          --overlay-every 4 --record "${OUT}/frames" ${extra}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(TIMESTAMP t1 "%s")
math(EXPR seconds "${t1} - ${t0}")
message("handtrack_live_freenect under fakenect: exit ${rc} after ${seconds} s\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "handtrack_live_freenect failed under fakenect (exit ${rc})")
endif()

foreach(f result/track.jsonl result/overlay_000000.png result/overlay_000004.png
          frames/intrinsics.json frames/frames.txt ${colour_files} frames/depth_000007.png)
  if(NOT EXISTS "${OUT}/${f}")
    message(FATAL_ERROR "handtrack_live_freenect did not write ${f}")
  endif()
endforeach()
if(DEPTH_ONLY)
  file(GLOB colour "${OUT}/frames/color_*")
  if(colour)
    message(FATAL_ERROR "--depth-only recorded colour images: ${colour}")
  endif()
endif()

# The ground truth of the first recorded frame (the hand barely moves over the recording).
file(STRINGS "${OUT}/recording/truth.txt" truth LIMIT_COUNT 1)
separate_arguments(truth UNIX_COMMAND "${truth}")
# Bounds of ±40 mm about it, in whole mm (math() is integer-only; if() compares decimals).
set(tolerance 40)
set(column 1)  # truth.txt: frame x y z
foreach(axis x y z)
  list(GET truth ${column} value)
  math(EXPR column "${column} + 1")
  string(REGEX REPLACE "\\..*" "" value "${value}")
  math(EXPR low_${axis} "${value} - ${tolerance}")
  math(EXPR high_${axis} "${value} + ${tolerance}")
endforeach()

file(STRINGS "${OUT}/result/track.jsonl" lines)
list(LENGTH lines n)
if(NOT n EQUAL frames)
  message(FATAL_ERROR "track.jsonl has ${n} lines, expected ${frames}")
endif()
set(i 0)
foreach(line IN LISTS lines)
  string(JSON frame ERROR_VARIABLE e1 GET "${line}" frame)
  string(JSON state ERROR_VARIABLE e2 GET "${line}" state)
  string(JSON x ERROR_VARIABLE e3 GET "${line}" pose position_x)
  string(JSON y ERROR_VARIABLE e4 GET "${line}" pose position_y)
  string(JSON z ERROR_VARIABLE e5 GET "${line}" pose position_z)
  string(JSON k ERROR_VARIABLE e6 LENGTH "${line}" keypoints)
  foreach(e e1 e2 e3 e4 e5 e6)
    if(NOT ${e} STREQUAL "NOTFOUND")
      message(FATAL_ERROR "track.jsonl line ${i} does not parse (${${e}}): ${line}")
    endif()
  endforeach()
  if(i EQUAL 0)
    set(expected initialising)
  else()
    set(expected tracking)
  endif()
  if(NOT frame EQUAL i OR NOT state STREQUAL expected OR NOT k EQUAL 21)
    message(FATAL_ERROR "track.jsonl line ${i}: frame ${frame}, state ${state}, ${k} keypoints; "
                        "expected frame ${i}, ${expected}, 21 keypoints")
  endif()
  # Near the truth in every axis: wrong depth units, colour order or intrinsics would put the
  # hand far off (or find none).
  foreach(axis x y z)
    if(${axis} LESS low_${axis} OR ${axis} GREATER high_${axis})
      message(FATAL_ERROR "track.jsonl line ${i}: position_${axis} = ${${axis}} mm, expected "
                          "${low_${axis}} to ${high_${axis}} (ground truth ± ${tolerance} mm)")
    endif()
  endforeach()
  math(EXPR i "${i} + 1")
endforeach()
