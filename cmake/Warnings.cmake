# Warnings for every sylva target. SYLVA_WERROR turns them into errors (on in CI and by default).
function(sylva_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2
  # (GCC bug 105329); they are not about our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
    # In a unity batch a .cpp file is no longer the main file, so GCC reports every class in a named
    # namespace holding an anonymous-namespace type (a private pimpl member) as -Wsubobject-linkage;
    # in a unity batch that is harmless (one TU), so the warning says nothing about our code there.
    if(SYLVA_UNITY_BUILD)
      target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
    endif()
  endif()
  if(SYLVA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
