# granmix_set_warnings(target): the project's warning policy.
function(granmix_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(GRANMIX_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
