# Warnings for ltlens' own targets. Third-party headers come from system include
# directories, so they stay quiet.
function(ltlens_set_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    if(LTLENS_WERROR)
        target_compile_options(${target} PRIVATE -Werror)
        # GCC 12 reports false -Wrestrict overlaps inside std::string's operator+ at -O3 (GCC
        # bug 105329, inlined libstdc++ code); it stays a warning so the release preset builds.
        if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
            target_compile_options(${target} PRIVATE -Wno-error=restrict)
        endif()
    endif()
endfunction()
