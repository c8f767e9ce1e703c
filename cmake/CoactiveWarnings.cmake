# Warning flags shared by every target of the project.
add_library(coactive_warnings INTERFACE)
target_compile_options(coactive_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(COACTIVE_WERROR)
  target_compile_options(coactive_warnings INTERFACE -Werror)
endif()
