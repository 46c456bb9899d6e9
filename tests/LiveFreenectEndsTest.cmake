# handtrack_live_freenect under fakenect on a recording that ends mid-run (fakenect running out,
# as a Kinect that is unplugged): the program must end in a clean state. Two runs:
#   --frames 1000 (more than the recording holds): exit code 1, one line on stderr "the Kinect
#   stopped sending frames after K of 1000", the summary line "tracked K frames" on stdout;
#   no --frames: exit code 0, the summary line and "the Kinect stopped sending frames".
# Both: track.jsonl holds K >= 1 whole records, frames 0..K-1, each line parsing as JSON with
# all 21 keypoints (docs/reliability_faults.md).
# Inputs: -DFAKENECT= -DPROGRAM= -DMAKE_RECORDING= -DOUT=
set(recorded 12)
set(interval 0.1)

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

foreach(mode asked open)
  if(mode STREQUAL "asked")
    set(frames_option --frames 1000)
    set(expected_rc 1)
  else()
    set(frames_option)
    set(expected_rc 0)
  endif()
  execute_process(
    COMMAND "${FAKENECT}" "${OUT}/recording" "${PROGRAM}" --headless ${frames_option}
            --particles 16 --generations 6 --threads 2 --output "${OUT}/${mode}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 100)
  message("${mode}: exit ${rc}\n${out}${err}")
  if(NOT rc STREQUAL "${expected_rc}")
    message(FATAL_ERROR "${mode}: exit ${rc}, expected ${expected_rc} (a crash or a hang is a "
                        "failure)")
  endif()
  if(NOT out MATCHES "tracked ([0-9]+) frames in")
    message(FATAL_ERROR "${mode}: no summary line on stdout: ${out}")
  endif()
  set(tracked ${CMAKE_MATCH_1})
  if(mode STREQUAL "asked")
    if(NOT err MATCHES "the Kinect stopped sending frames after ${tracked} of 1000\n")
      message(FATAL_ERROR "${mode}: stderr does not say where the stream stopped: ${err}")
    endif()
  elseif(NOT err MATCHES "the Kinect stopped sending frames\n")
    message(FATAL_ERROR "${mode}: stderr does not say that the stream stopped: ${err}")
  endif()
  if(tracked LESS 1 OR tracked GREATER ${recorded})
    message(FATAL_ERROR "${mode}: tracked ${tracked} frames of a ${recorded}-frame recording")
  endif()

  # track.jsonl: whole lines, one per tracked frame, the last one complete and newline-ended.
  file(READ "${OUT}/${mode}/track.jsonl" text)
  if(NOT text MATCHES "\n$")
    message(FATAL_ERROR "${mode}: track.jsonl does not end with a whole line")
  endif()
  file(STRINGS "${OUT}/${mode}/track.jsonl" lines)
  list(LENGTH lines n)
  if(NOT n EQUAL tracked)
    message(FATAL_ERROR "${mode}: track.jsonl has ${n} lines, the summary says ${tracked} frames")
  endif()
  set(i 0)
  foreach(line IN LISTS lines)
    string(JSON frame ERROR_VARIABLE e1 GET "${line}" frame)
    string(JSON k ERROR_VARIABLE e2 LENGTH "${line}" keypoints)
    string(JSON units ERROR_VARIABLE e3 GET "${line}" units length)
    foreach(e e1 e2 e3)
      if(NOT ${e} STREQUAL "NOTFOUND")
        message(FATAL_ERROR "${mode}: track.jsonl line ${i} does not parse (${${e}}): ${line}")
      endif()
    endforeach()
    if(NOT frame EQUAL i OR NOT k EQUAL 21 OR NOT units STREQUAL "mm")
      message(FATAL_ERROR "${mode}: track.jsonl line ${i}: frame ${frame}, ${k} keypoints")
    endif()
    math(EXPR i "${i} + 1")
  endforeach()
endforeach()
