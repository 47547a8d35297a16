# The service side: install layout, units, sysusers/tmpfiles/udev, --check-config.
# (The daemon run as the service user is tests/python/test_service.py.)
add_test(NAME service.install_tree
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_tree.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(service.install_tree PROPERTIES TIMEOUT 300)
add_test(NAME service.check_config
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_config.sh $<TARGET_FILE:fovead> ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME service.packages
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packages.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(service.packages PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# The dpkg -i round trip of those packages: skipped (77) unless FOVEA_TEST_DPKG=1.
add_test(NAME service.packages_dpkg
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packages_dpkg.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(service.packages_dpkg PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 DEPENDS service.packages)
# Each of these runs `cmake --install` on the one build folder (its
# install_manifest.txt is shared): one at a time.
set_tests_properties(service.install_tree service.packages service.packages_dpkg PROPERTIES
  RESOURCE_LOCK fovea_build_install)
add_test(NAME service.doctor COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/doctor.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(service.doctor PROPERTIES TIMEOUT 60)
