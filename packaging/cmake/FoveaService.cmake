# Installs the service side of Fovea: units, sysusers/tmpfiles/udev files,
# the udev helper, the default configuration and the man pages, plus the
# Python client. Components (one Debian package each, packaging/make_debs.sh):
#   daemon    fovead, fovea, fovea-sim/-decode/-probe, units, config, udev
#   lib       libfovea.so.1            dev   headers, pkg-config, CMake package
#   python    the fovea Python package and its console scripts (fovea-plot, ...)
#   renderer  fovea-view
#
# Files naming other installed paths (units, udev rules) are filled in at
# install time, so `cmake --install build --prefix P` gets P in ExecStart=
# even when the build was configured with another prefix.

set(FOVEA_SYSTEMD_UNITDIR "" CACHE STRING "system unit folder (default: PREFIX/lib/systemd/system)")
set(FOVEA_SYSTEMD_USERUNITDIR "" CACHE STRING "user unit folder (default: PREFIX/lib/systemd/user)")
set(FOVEA_UDEV_RULESDIR "" CACHE STRING "udev rules folder (default: PREFIX/lib/udev/rules.d)")
set(FOVEA_PYTHON_DIR "lib/python3/dist-packages" CACHE STRING
    "where the Python client goes, relative to PREFIX (Debian's python3 reads /usr/lib/python3/dist-packages)")
set(FOVEA_PYTHON_INTERPRETER "/usr/bin/python3" CACHE STRING "the #! line of the Python launchers")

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

# The package's console scripts, read from pyproject.toml's [project.scripts]
# (the one list pip installs from too), each as a launcher in bin/ with its
# man page: `fovea plot` and `fovea compare` run them.
file(STRINGS ${PROJECT_SOURCE_DIR}/clients/python/pyproject.toml _pyproject)
set(_in_scripts FALSE)
foreach(_line IN LISTS _pyproject)
  if(_line MATCHES "^\\[")
    string(COMPARE EQUAL "${_line}" "[project.scripts]" _in_scripts)
  elseif(_in_scripts AND _line MATCHES "^([a-z0-9-]+) *= *\"([A-Za-z0-9_.]+):([A-Za-z0-9_]+)\"")
    set(FOVEA_LAUNCHER_NAME ${CMAKE_MATCH_1})
    set(FOVEA_LAUNCHER_MODULE ${CMAKE_MATCH_2})
    set(FOVEA_LAUNCHER_FUNCTION ${CMAKE_MATCH_3})
    configure_file(${CMAKE_CURRENT_LIST_DIR}/python_launcher.in ${PROJECT_BINARY_DIR}/launchers/${FOVEA_LAUNCHER_NAME} @ONLY)
    install(PROGRAMS ${PROJECT_BINARY_DIR}/launchers/${FOVEA_LAUNCHER_NAME} DESTINATION ${CMAKE_INSTALL_BINDIR}
            COMPONENT python)
    if(NOT EXISTS ${_man}/${FOVEA_LAUNCHER_NAME}.1)
      message(FATAL_ERROR "pyproject.toml declares ${FOVEA_LAUNCHER_NAME}, and packaging/man has no ${FOVEA_LAUNCHER_NAME}.1")
    endif()
    install(FILES ${_man}/${FOVEA_LAUNCHER_NAME}.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT python)
  endif()
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/clients/python/pyproject.toml)
