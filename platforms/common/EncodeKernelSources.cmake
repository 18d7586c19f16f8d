# Writes OUTPUT, a C++ file defining DensityPlugin::CommonDensityKernelSources::<name> for
# each device source <name>.cc in KERNEL_DIR (run as `cmake -P` at build time).
file(GLOB kernel_files "${KERNEL_DIR}/*.cc")
list(SORT kernel_files)
set(text "/* Generated from platforms/common/src/kernels/*.cc by EncodeKernelSources.cmake: do not edit. */\n\n")
string(APPEND text "#include \"CommonDensityKernelSources.h\"\n\nusing namespace DensityPlugin;\n\n")
foreach(file ${kernel_files})
    get_filename_component(name "${file}" NAME_WE)
    file(READ "${file}" content)
    # A raw string literal keeps the source as it is; the delimiter cannot occur in it.
    string(APPEND text "const std::string CommonDensityKernelSources::${name} = R\"DENSITYSRC(${content})DENSITYSRC\";\n\n")
endforeach()
file(WRITE "${OUTPUT}.tmp" "${text}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUTPUT}.tmp" "${OUTPUT}")
file(REMOVE "${OUTPUT}.tmp")
