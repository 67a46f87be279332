# ltlens_add_environment(NAME name SOURCES file...)
#
# Builds an ltlens environment plugin: a shared library lib<name>.so whose one exported symbol is
# the entry point LTLENS_ENVIRONMENT_PLUGIN defines. It links only the SDK (headers and
# nlohmann_json); everything else in it stays hidden, so two plugins never clash.
function(ltlens_add_environment)
    cmake_parse_arguments(ARG "" "NAME" "SOURCES" ${ARGN})
    if(NOT ARG_NAME OR NOT ARG_SOURCES)
        message(FATAL_ERROR "ltlens_add_environment: give NAME and SOURCES")
    endif()
    add_library(${ARG_NAME} MODULE ${ARG_SOURCES})
    target_link_libraries(${ARG_NAME} PRIVATE ltlens::sdk)
    target_compile_features(${ARG_NAME} PRIVATE cxx_std_20)
    set_target_properties(${ARG_NAME} PROPERTIES
        PREFIX "lib"
        CXX_EXTENSIONS OFF
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON)
    # A plugin with an unresolved symbol should fail to link, not to load.
    target_link_options(${ARG_NAME} PRIVATE -Wl,--no-undefined)
endfunction()
