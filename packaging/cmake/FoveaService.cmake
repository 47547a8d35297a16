# Installs the service side of Fovea: units, sysusers/tmpfiles/udev files,
# the udev helper, the default configuration and the man pages, plus the
# Python client. Components (one Debian package each, packaging/make_debs.sh):
#   daemon    fovead, fovea, fovea-sim/-decode/-probe, units, config, udev
#   lib       libfovea.so.1            dev   headers, pkg-config, CMake package
#   python    the fovea Python package renderer  fovea-view
#
# Files naming other installed paths (units, udev rules) are filled in at
# install time, so `cmake --install build --prefix P` gets P in ExecStart=
# even when the build was configured with another prefix.

set(FOVEA_SYSTEMD_UNITDIR "" CACHE STRING "system unit folder (default: PREFIX/lib/systemd/system)")
set(FOVEA_SYSTEMD_USERUNITDIR "" CACHE STRING "user unit folder (default: PREFIX/lib/systemd/user)")
set(FOVEA_UDEV_RULESDIR "" CACHE STRING "udev rules folder (default: PREFIX/lib/udev/rules.d)")
set(FOVEA_PYTHON_DIR "lib/python3/dist-packages" CACHE STRING
    "where the Python client goes, relative to PREFIX (Debian's python3 reads /usr/lib/python3/dist-packages)")

install(CODE "
  set(FOVEA_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(FOVEA_BINARY_DIR \"${PROJECT_BINARY_DIR}\")
  set(FOVEA_REL_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(FOVEA_REL_LIBEXECDIR \"${CMAKE_INSTALL_LIBEXECDIR}\")
  set(FOVEA_REL_DOCDIR \"${CMAKE_INSTALL_DATAROOTDIR}/doc/fovea\")
  set(FOVEA_UNITDIR_OPT \"${FOVEA_SYSTEMD_UNITDIR}\")
  set(FOVEA_USERUNITDIR_OPT \"${FOVEA_SYSTEMD_USERUNITDIR}\")
  set(FOVEA_UDEVDIR_OPT \"${FOVEA_UDEV_RULESDIR}\")
  include(\"${CMAKE_CURRENT_LIST_DIR}/install_service_files.cmake\")
" COMPONENT daemon)

set(_man ${PROJECT_SOURCE_DIR}/packaging/man)
install(FILES ${_man}/fovead.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8 COMPONENT daemon)
install(FILES ${_man}/fovea.1 ${_man}/fovea-sim.1 ${_man}/fovea-decode.1 ${_man}/fovea-probe.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT daemon)
install(FILES ${PROJECT_SOURCE_DIR}/docs/service.md ${PROJECT_SOURCE_DIR}/docs/configuration.md
              ${PROJECT_SOURCE_DIR}/docs/devices.md
        DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/fovea COMPONENT daemon)
if(TARGET fovea-view)
  install(FILES ${_man}/fovea-view.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT renderer)
endif()

install(DIRECTORY ${PROJECT_SOURCE_DIR}/clients/python/fovea DESTINATION ${FOVEA_PYTHON_DIR}
        COMPONENT python PATTERN __pycache__ EXCLUDE PATTERN "*.pyc" EXCLUDE)
