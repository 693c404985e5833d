# Installs the build tree to a scratch prefix and builds and runs the consumer against it.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(rc OR NOT out MATCHES "\"order\": 3")
  message(FATAL_ERROR "the consumer did not run: ${rc} ${out}")
endif()

# The "link it into your GL app" example as docs/host-app.md has a user build it: the installed
# copy (share/prtlight/examples/host_app) copied into an empty folder and built against the
# prefix; run for a few frames under xvfb-run when it is there. Its own shader must see the
# lights: a lit centre pixel. The installed copy must be the source tree's sample.
set(example ${prefix}/share/prtlight/examples/host_app)
foreach(f CMakeLists.txt main.cpp)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${example}/${f} ${HOST_APP_DIR}/${f}
                  RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "the installed example's ${f} is missing or differs from samples/host_app")
  endif()
endforeach()
file(MAKE_DIRECTORY ${WORK_DIR}/empty)
file(COPY ${example} DESTINATION ${WORK_DIR}/empty)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/empty/host_app -B ${WORK_DIR}/host_app
                        -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                        RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring samples/host_app failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/host_app RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building samples/host_app failed: ${rc}")
endif()
if(XVFB_RUN)
  execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24" ${WORK_DIR}/host_app/host_app --frames 3
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc OR NOT out MATCHES "centre pixel 0\\.[0-9]*[1-9]")
    message(FATAL_ERROR "host_app did not draw a lit sphere: ${rc} ${out} ${err}")
  endif()
  message(STATUS "host_app: ${out}")
endif()
