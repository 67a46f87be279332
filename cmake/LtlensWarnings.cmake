# Warnings for ltlens' own targets. Third-party headers come from system include
# directories, so they stay quiet.
function(ltlens_set_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    if(LTLENS_WERROR)
        target_compile_options(${target} PRIVATE -Werror)
    endif()
endfunction()
