# The unit_layers test (cmake -P): through the include path of one kernel layer (INCLUDES, e.g.
# cfw_dynamics's), that layer's public header compiles (OWN) and the headers of the layers above
# it are not found (ABOVE): the build's layers let no lower layer include a higher one.
# Both lists come '|'-separated (a ';' would split the test's command line).
string(REPLACE "|" ";" INCLUDES "${INCLUDES}")
string(REPLACE "|" ";" ABOVE "${ABOVE}")
list(TRANSFORM INCLUDES PREPEND -I)
set(probe ${CMAKE_CURRENT_BINARY_DIR}/unit_layers_probe.cpp)
function(probe header expect_found)
  file(WRITE ${probe} "#include <cfw/${header}>\n")
  execute_process(COMMAND ${COMPILER} -std=c++20 -fsyntax-only ${INCLUDES} ${probe}
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(expect_found AND NOT status EQUAL 0)
    message(FATAL_ERROR "cfw/${header} does not compile through its own layer's include path:\n${errors}")
  endif()
  if(NOT expect_found AND NOT errors MATCHES "cfw/${header}: No such file")
    message(FATAL_ERROR "cfw/${header}, of a higher layer, is visible through this layer's include path (status ${status}):\n${errors}")
  endif()
endfunction()
probe(${OWN} TRUE)
foreach(header IN LISTS ABOVE)
  probe(${header} FALSE)
endforeach()
file(REMOVE ${probe})
