# CTest mcap_reference_reader: mcap_sample writes a complete and a truncated recording, the MCAP
# reference reader (tests/js/mcap_check.mjs, @mcap/core) reads both; the counts, times, schemas
# and first messages must be what mcap_sample wrote.
#   cmake -DSAMPLE=<mcap_sample> -DNODE=<node> -DJS_DIR=<tests/js> -DOUT_DIR=<dir> -P mcap_check.cmake
if(NOT NODE OR NOT EXISTS "${NODE}")
  find_program(node_now NAMES node nodejs)  # installed since cmake ran?
  set(NODE "${node_now}")
endif()
if(NOT NODE)
  message(FATAL_ERROR "node (Node.js) not found: install it (apt-get install nodejs), then run "
                      "`npm ci --prefix tests/js`")
endif()
if(NOT EXISTS "${JS_DIR}/node_modules/@mcap/core/package.json")
  message(FATAL_ERROR "${JS_DIR}/node_modules/@mcap/core is missing: run `npm ci --prefix tests/js`")
endif()

file(REMOVE_RECURSE "${OUT_DIR}")
execute_process(COMMAND "${SAMPLE}" "${OUT_DIR}" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "mcap_sample failed (${rc}): ${err}")
endif()

# Runs the reference reader on FILE (with the extra ARGN) and leaves its JSON in `json`.
function(reference_read file)
  execute_process(COMMAND "${NODE}" "${JS_DIR}/mcap_check.mjs" ${ARGN} "${file}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the reference reader failed on ${file} (${rc}):\n${err}${out}")
  endif()
  message(STATUS "${file}:\n${out}")
  set(json "${out}" PARENT_SCOPE)
endfunction()

# expect(EXPECTED KEY...): the value at KEY... in `json` equals EXPECTED.
function(expect expected)
  string(JSON value ERROR_VARIABLE error GET "${json}" ${ARGN})
  if(error)
    message(SEND_ERROR "${ARGN}: ${error}")
  elseif(NOT value STREQUAL expected)
    message(SEND_ERROR "${ARGN}: '${value}', expected '${expected}'")
  endif()
endfunction()

# Times as mcap_sample writes them: message i of /adcs/attitude at T0 + i * 10 ms, of /can/can0
# 1 ms later; 40 of each flushed before the cut, 20 more after it.
reference_read("${OUT_DIR}/complete.mcap")
expect(McapIndexedReader reader)
expect(ON complete)
expect(hil profile)
expect(120 messageCount)
expect(120 statistics messageCount)
expect(2 statistics schemaCount)
expect(2 statistics channelCount)
expect(60 statistics channelMessageCounts 1)
expect(60 topics /adcs/attitude count)
expect(1700000000000000000 topics /adcs/attitude firstLogTime)
expect(1700000000590000000 topics /adcs/attitude lastLogTime)
expect(hil.msg.Attitude topics /adcs/attitude schemaName)
expect(jsonschema topics /adcs/attitude schemaEncoding)
expect(json topics /adcs/attitude messageEncoding)
expect(0 topics /adcs/attitude firstMessage t_ns)
expect(60 topics /can/can0 count)
expect(1700000000001000000 topics /can/can0 firstLogTime)
expect(1700000000591000000 topics /can/can0 lastLogTime)
expect(hil.can.Frame topics /can/can0 schemaName)
expect(DEAD topics /can/can0 firstMessage data)
string(JSON chunks GET "${json}" statistics chunkCount)
if(chunks LESS 3)
  message(SEND_ERROR "${chunks} chunks: mcap_sample should close several by size")
endif()

reference_read("${OUT_DIR}/truncated.mcap" --truncated)
expect(McapStreamReader reader)
expect(OFF complete)
expect(80 messageCount)
expect(40 topics /adcs/attitude count)
expect(1700000000390000000 topics /adcs/attitude lastLogTime)
expect(0 topics /adcs/attitude firstMessage t_ns)
expect(40 topics /can/can0 count)
expect(json topics /can/can0 messageEncoding)
