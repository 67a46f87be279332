# ltlens-pyhost: the process that runs a user's Python environment (docs/environments/python.md).
# One runs per worker thread, so Python's GIL never serialises the worker pool; it embeds
# Debian's python3 through pybind11 and speaks core/env/python/wire.h with ltlens.
add_executable(ltlens-pyhost main.cpp python_host.cpp ${PROJECT_SOURCE_DIR}/core/env/python/wire.cpp)
target_include_directories(ltlens-pyhost PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(ltlens-pyhost PRIVATE pybind11::embed)
target_compile_definitions(ltlens-pyhost PRIVATE LTLENS_PYTHON_EXECUTABLE="${Python_EXECUTABLE}")
ltlens_set_warnings(ltlens-pyhost)
# Installed beside the plugins, where the programs in PREFIX/bin look for it.
install(TARGETS ltlens-pyhost RUNTIME DESTINATION lib/ltlens)
# Every program of the tree can run Python environments as soon as it is built.
add_dependencies(ltlens_core ltlens-pyhost)
# pybind11's types are hidden; a class holding them must be too.
set_target_properties(ltlens-pyhost PROPERTIES CXX_VISIBILITY_PRESET hidden)
