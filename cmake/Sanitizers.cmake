# SYLVA_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
if(SYLVA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# SYLVA_SANITIZE_THREAD=ON builds everything with ThreadSanitizer (not combinable with the above).
# .ci/run builds only the concurrency tests this way (tests/concurrency).
option(SYLVA_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
if(SYLVA_SANITIZE_THREAD)
  if(SYLVA_SANITIZE)
    message(FATAL_ERROR "SYLVA_SANITIZE (ASan + UBSan) and SYLVA_SANITIZE_THREAD cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_compile_definitions(SYLVA_TSAN)
  add_link_options(-fsanitize=thread)
endif()
