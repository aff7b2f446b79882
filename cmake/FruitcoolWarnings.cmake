# Warning flags of docs/STYLE.md, -Werror on request, sanitizers on request.
set(FC_WARNING_FLAGS -Wall -Wextra -Wshadow -Wundef -Wstrict-prototypes
  -Wmissing-prototypes -Wdouble-promotion -Wfloat-equal -Wvla)
if(FC_WERROR)
  list(APPEND FC_WARNING_FLAGS -Werror)
endif()

if(FC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

function(fc_warnings tgt)
  target_compile_options(${tgt} PRIVATE ${FC_WARNING_FLAGS})
endfunction()
