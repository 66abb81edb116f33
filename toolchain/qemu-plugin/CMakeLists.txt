# pampc_insn_count: qemu-user TCG plugin (host shared library) counting guest instructions, used
# by toolchain/timing/instructions-armhf.sh. Host only: it is loaded by the x86-64 qemu-arm.
# Added from toolchain/timing/CMakeLists.txt (not a cross build).
enable_language(C)
add_library(pampc_insn_count MODULE insn_count.c)
set_target_properties(pampc_insn_count PROPERTIES C_STANDARD 11 C_VISIBILITY_PRESET hidden
                      PREFIX "lib")
target_compile_options(pampc_insn_count PRIVATE -Wall -Wextra -Werror)
# The qemu_plugin_* functions are resolved against the qemu executable when it dlopen()s us.
