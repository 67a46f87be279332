add_subdirectory(cli)
add_subdirectory(gui)
add_subdirectory(icon)
add_subdirectory(pyhost)
