# One warnings helper for every target of the project (STYLE.md: "Comments and build").
function(pipescan_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
    -Wimplicit-fallthrough -Wmisleading-indentation)
  if(PIPESCAN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(PIPESCAN_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
