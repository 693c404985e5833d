# Whole-project tests. Each module's own tests sit beside its code (<module>/tests/) and are
# registered by its CMakeLists; this folder holds what crosses modules: the install and
# find_package consumer, the main job, the viewer, and the shared data (scenes/, goldens/).

# The installed package: install to a scratch prefix, then configure and build a consumer that
# uses find_package(prtlight) and links prtlight::runtime and prtlight::io.
find_program(PRTLIGHT_XVFB_RUN xvfb-run)
if(TARGET prtlight_gl)
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -DHOST_APP_DIR=${PROJECT_SOURCE_DIR}/samples/host_app -DXVFB_RUN=${PRTLIGHT_XVFB_RUN}
                 -DTUTORIAL=${PROJECT_SOURCE_DIR}/docs/host-app.md
                 -DTUTORIAL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer/tutorial
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
endif()

# The main job and the sample viewer, as users run them.
if(TARGET prtlight_demo)
  add_test(NAME demo_main_job
           COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:prtlight_demo> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/demo_out
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/demo_check.cmake)
  set_tests_properties(demo_main_job PROPERTIES COST 80)
endif()
if(TARGET prtlight_viewer AND TARGET prtlight_cli AND PRTLIGHT_XVFB_RUN)
  add_test(NAME viewer_under_xvfb
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_xvfb.sh $<TARGET_FILE:prtlight_viewer>
                   $<TARGET_FILE:prtlight_cli> ${PROJECT_SOURCE_DIR}/samples/viewer/scene.json)
  set_tests_properties(viewer_under_xvfb PROPERTIES COST 80)
endif()

# prtlight's three.js exports checked by the real three.js (npm, pinned; scripts/install-deps.sh
# installs it): lat-long, cube faces in three.js's convention, and an extracted sun.
find_program(PRTLIGHT_NODE node)
if(TARGET prtlight_cli)
  if(PRTLIGHT_NODE)
    add_test(NAME threejs_exports
             COMMAND ${PRTLIGHT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/threejs/check_exports.mjs
                     $<TARGET_FILE:prtlight_cli>
                     /usr/share/blender/datafiles/studiolights/world/forest.exr
                     /usr/share/blender/datafiles/studiolights/world/sunset.exr
                     ${CMAKE_CURRENT_BINARY_DIR}/threejs_scratch)
    # The web module's reader against files prtlight wrote (docs/web.md).
    add_test(NAME web_module_reader
             COMMAND ${PRTLIGHT_NODE} ${PROJECT_SOURCE_DIR}/web/prtlight-three/test/reader_test.mjs
                     $<TARGET_FILE:prtlight_cli> ${CMAKE_CURRENT_BINARY_DIR}/web_reader_scratch)
    # The room in three.js in Debian's chromium, three.js's own grid against prtlight's, scored
    # against the reference renderer (tests/web/browser_test.mjs). Plain stage only: the
    # sanitizer scripts leave it out. Fails, never skips, without chromium or puppeteer-core.
    add_test(NAME web_browser
             COMMAND ${PRTLIGHT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/browser_test.mjs
                     $<TARGET_FILE:prtlight_cli> ${CMAKE_CURRENT_BINARY_DIR}/web_browser_scratch)
    # COST: CTest starts the costliest tests first, so that on a fresh build folder (no timing
    # data yet, as in CI) this one overlaps the rest instead of running alone at the end.
    # The timeout is a hang guard, not a speed gate: alone it takes 190-250 s on this VM.
    set_tests_properties(web_browser PROPERTIES TIMEOUT 900 COST 400)
  else()
    # Never silently absent: without node the checks fail and say why.
    foreach(name threejs_exports web_module_reader web_browser)
      add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "node not found: run scripts/install-deps.sh")
      set_tests_properties(${name} PROPERTIES WILL_FAIL TRUE)
    endforeach()
  endif()
endif()
