# Warnings that every target of ours carries; third-party headers come in as SYSTEM.
add_library(btdmp_warnings INTERFACE)
target_compile_options(btdmp_warnings INTERFACE -Wall -Wextra -Werror -Wshadow)
