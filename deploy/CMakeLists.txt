# What `cmake --install` lays out besides the programs (README "Install"):
#   <prefix>/share/ffteleop/dds/ffteleop_profiles.xml   (common/edge/dds)
#   <prefix>/share/ffteleop/experiments/*.pbtxt         ready experiment files
#   <prefix>/share/ffteleop/security/make-pki.sh        DDS Security material
#   <prefix>/lib/systemd/system/ffteleop-*@.service     one unit per role
#   <prefix>/lib/sysusers.d/ffteleop.conf               the user the units run as
#   <prefix>/etc/ffteleop/*.env.example                 their environment files
include(GNUInstallDirs)

install(DIRECTORY experiments/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ffteleop/experiments
  FILES_MATCHING PATTERN "*.pbtxt")
install(PROGRAMS security/make-pki.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/ffteleop/security)

# The units name the installed programs and environment files, so they are
# written at install time, for the prefix given then (cmake --install --prefix).
foreach(role slave master netem)
  install(CODE "
    set(FFTELEOP_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    set(FFTELEOP_SYSCONFDIR \"\${CMAKE_INSTALL_PREFIX}/etc\")
    configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/ffteleop-${role}@.service.in\"
      \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/ffteleop-${role}@.service\" @ONLY)
    message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/ffteleop-${role}@.service\")
  ")
  install(FILES systemd/${role}.env.example DESTINATION etc/ffteleop)
endforeach()
# lib/, not CMAKE_INSTALL_LIBDIR: systemd looks in <prefix>/lib/sysusers.d only.
install(FILES systemd/ffteleop.sysusers DESTINATION lib/sysusers.d RENAME ffteleop.conf)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
