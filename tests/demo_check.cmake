# Runs the demo (the README's main job) into WORK_DIR and checks its report: every image was
# written, gradients lower the error against the reference for one sample and for eight (the
# seed's figure; Annen04), and the volume looked up per pixel stays near the order-3 floor.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${DEMO} ${WORK_DIR} RESULT_VARIABLE code)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "demo exited with ${code}")
endif()
file(READ ${WORK_DIR}/demo.json report)
foreach(name one_sample one_sample_gradient eight_samples eight_samples_gradient)
  string(JSON err_${name} GET "${report}" images ${name} relative_rms)
  if(NOT EXISTS ${WORK_DIR}/${name}.png)
    message(FATAL_ERROR "${name}.png missing")
  endif()
endforeach()
if(NOT EXISTS ${WORK_DIR}/ground_truth.exr OR NOT EXISTS ${WORK_DIR}/figure.png)
  message(FATAL_ERROR "ground truth or figure missing")
endif()
# CMake compares numbers as floats with LESS.
if(NOT err_one_sample_gradient LESS err_one_sample OR NOT err_eight_samples_gradient LESS err_eight_samples)
  message(FATAL_ERROR "gradients did not help: one ${err_one_sample} -> ${err_one_sample_gradient}, "
                      "eight ${err_eight_samples} -> ${err_eight_samples_gradient}")
endif()
# The volume looked up per pixel: 6.7 % against the reference with the shadowed transport (the
# order-3 floor is 6.1 %), 36 % with the old unshadowed bake; fail well before that.
string(JSON err_volume GET "${report}" images volume_per_pixel relative_rms)
string(JSON err_floor GET "${report}" error_floor_order3)
if(NOT err_volume LESS 0.15)
  message(FATAL_ERROR "the volume looked up per pixel is ${err_volume} off the reference (floor ${err_floor})")
endif()
message(STATUS "demo errors: one ${err_one_sample} -> ${err_one_sample_gradient}, eight ${err_eight_samples} -> ${err_eight_samples_gradient}")
