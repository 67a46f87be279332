# What `cmake --install` and the Debian package put where (docs/install.md). The programs find
# the bundled data relative to themselves (core/util/install_paths), so every prefix works:
#   bin/                      ltlens, ltlens-cli
#   lib/ltlens/ltlens-pyhost  the host process of Python environments
#   lib/ltlens/plugins/       the example environment plugins (and a user's own)
#   include/ltlens/, LIBDIR/cmake/ltlens/   the SDK
#   share/ltlens/             experiments, maps, policies, examples
#   share/applications/, share/icons/hicolor/, share/mime/packages/   launcher, icon, file types
set(LTLENS_DATA_DESTINATION ${CMAKE_INSTALL_DATADIR}/ltlens)
set(LTLENS_PLUGIN_DESTINATION lib/ltlens/plugins) # not LIBDIR: the programs look in PREFIX/lib

install(DIRECTORY resources/experiments resources/maps resources/policies
        DESTINATION ${LTLENS_DATA_DESTINATION})
install(DIRECTORY examples DESTINATION ${LTLENS_DATA_DESTINATION}
        PATTERN "__pycache__" EXCLUDE PATTERN "build" EXCLUDE)

# The example environment plugins, built here from the same sources a user builds from the
# installed SDK (examples/environments/*/CMakeLists.txt).
option(LTLENS_EXAMPLE_PLUGINS "Build and install the example environment plugins" ON)
if(LTLENS_EXAMPLE_PLUGINS)
    foreach(example key_door point_mass)
        ltlens_add_environment(NAME ${example}
            SOURCES ${PROJECT_SOURCE_DIR}/examples/environments/${example}/${example}.cpp)
        ltlens_set_warnings(${example})
        install(TARGETS ${example} LIBRARY DESTINATION ${LTLENS_PLUGIN_DESTINATION})
    endforeach()
endif()
install(DIRECTORY DESTINATION ${LTLENS_PLUGIN_DESTINATION})

install(FILES resources/desktop/ltlens.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES resources/desktop/ltlens-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
        RENAME ltlens.xml)
install(FILES resources/desktop/ltlens.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
install(DIRECTORY ${PROJECT_BINARY_DIR}/icons/ DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor)
install(FILES COPYING DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES resources/desktop/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The Debian package: cpack -G DEB in a build folder (docs/install.md). Its dependencies are the
# runtime packages of the libraries the programs link (dpkg-shlibdeps), plus the Qt plugins they
# load at run time, which no linker sees.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ltlens)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "explain reinforcement-learning policies as linear temporal logic formulas")
set(CPACK_PACKAGE_DESCRIPTION
    "ltlens searches a lattice of formulas F(phi_F) & G(phi_G) for the one whose optimal policy is closest to a given policy (weighted KL divergence), and shows the search, the candidates and the per-state action distributions in a desktop explorer. It comes with a command-line program, run stores, exports and an SDK for environment plugins.")
set(CPACK_PACKAGE_CONTACT "ltlens developers <ltlens@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/COPYING)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT) # ltlens_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins, libqt6svg6")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libopenblas0-openmp")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-torch, python3-numpy")
include(CPack)
