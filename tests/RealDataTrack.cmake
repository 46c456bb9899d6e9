# Runs handtrack_track on a folder of real depth-only frames (numbered 16-bit PNGs, e.g.
# ../shared/realdata/sr305-20210326-231615/) with their intrinsics file, and checks that every
# frame produced a record (and an overlay) without an error, with the hand, where one is found,
# at a depth that real hands have in front of such a camera (wrong depth units put it metres off).
# The frames are every 20th of a recording, not consecutive, so every frame is estimated from
# itself (--init every); each fit must reach a confidence of a fit on the hand (>= 0.45: these
# score 0.52-0.62; tracked from the previous of these frames instead, three fits missed the hand
# and scored 0.01-0.18).
# Inputs: -DTRACK= (handtrack_track) -DDATA= (the folder) -DINTRINSICS= (its JSON) -DOUT=
file(GLOB frames_png RELATIVE "${DATA}" "${DATA}/*.png")
list(FILTER frames_png INCLUDE REGEX "^[0-9]+\\.png$")
list(LENGTH frames_png frames)
if(frames EQUAL 0)
  message(FATAL_ERROR "${DATA} holds no numbered depth images <number>.png")
endif()

file(REMOVE_RECURSE "${OUT}")
execute_process(
  COMMAND "${TRACK}" --input "${DATA}" --intrinsics "${INTRINSICS}" --output "${OUT}" --overlay
          --init every --threads 2
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("handtrack_track on ${DATA}: exit ${rc}\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "handtrack_track failed on ${DATA} (exit ${rc})")
endif()

file(STRINGS "${OUT}/track.jsonl" lines)
list(LENGTH lines n)
if(NOT n EQUAL frames)
  message(FATAL_ERROR "track.jsonl has ${n} records for ${frames} frames")
endif()
set(i 0)
set(with_hand 0)
foreach(line IN LISTS lines)
  string(JSON frame ERROR_VARIABLE e1 GET "${line}" frame)
  string(JSON state ERROR_VARIABLE e2 GET "${line}" state)
  string(JSON z ERROR_VARIABLE e3 GET "${line}" pose position_z)
  string(JSON k ERROR_VARIABLE e4 LENGTH "${line}" keypoints)
  string(JSON confidence ERROR_VARIABLE e5 GET "${line}" confidence)
  foreach(e e1 e2 e3 e4 e5)
    if(NOT ${e} STREQUAL "NOTFOUND")
      message(FATAL_ERROR "track.jsonl record ${i} does not parse (${${e}}): ${line}")
    endif()
  endforeach()
  if(NOT frame EQUAL i OR NOT k EQUAL 21)
    message(FATAL_ERROR "track.jsonl record ${i}: frame ${frame}, ${k} keypoints")
  endif()
  if(NOT state STREQUAL "no_hand")
    math(EXPR with_hand "${with_hand} + 1")
    string(REGEX REPLACE "\\..*" "" z_mm "${z}")
    if(confidence LESS 0.45)
      message(FATAL_ERROR "track.jsonl record ${i}: confidence ${confidence} < 0.45, the fit is "
                          "not on the hand")
    endif()
    if(z_mm LESS 250 OR z_mm GREATER 1200)
      message(FATAL_ERROR "track.jsonl record ${i}: the hand is at z = ${z} mm; the frames show "
                          "it at 0.4-0.6 m (wrong depth unit or intrinsics?)")
    endif()
  endif()
  math(EXPR i "${i} + 1")
endforeach()
if(with_hand EQUAL 0)
  message(FATAL_ERROR "no frame of ${DATA} found a hand")
endif()
math(EXPR last "${frames} - 1")
foreach(i RANGE ${last})
  set(name "000000${i}")
  string(LENGTH "${name}" length)
  math(EXPR start "${length} - 6")
  string(SUBSTRING "${name}" ${start} 6 name)
  if(NOT EXISTS "${OUT}/overlay_${name}.png")
    message(FATAL_ERROR "handtrack_track wrote no overlay_${name}.png")
  endif()
endforeach()
