# acl_compare (bench/acl_compare/README.md): bonestream beside ACL, built only when the user
# points CMake at an ACL checkout outside the project tree:
#   cmake -S . -B build -DBONESTREAM_ACL_DIR=/path/to/acl -DBONESTREAM_RTM_DIR=/path/to/rtm
# ACL and RTM are header-only; nothing of theirs is copied into this tree. Never needed by the
# tests or CI.
set(BONESTREAM_RTM_DIR "" CACHE PATH "RTM (Realtime Math) checkout for acl_compare; default: ACL_DIR/external/rtm")
if(NOT BONESTREAM_RTM_DIR)
  set(BONESTREAM_RTM_DIR "${BONESTREAM_ACL_DIR}/external/rtm")
endif()
if(NOT EXISTS "${BONESTREAM_ACL_DIR}/includes/acl/version.h")
  message(FATAL_ERROR "BONESTREAM_ACL_DIR=${BONESTREAM_ACL_DIR}: no includes/acl/version.h (an ACL checkout, github.com/nfrechette/acl)")
endif()
if(NOT EXISTS "${BONESTREAM_RTM_DIR}/includes/rtm/math.h")
  message(FATAL_ERROR "BONESTREAM_RTM_DIR=${BONESTREAM_RTM_DIR}: no includes/rtm/math.h (an RTM checkout, github.com/nfrechette/rtm)")
endif()
add_executable(acl_compare acl_compare.cpp)
# SYSTEM: ACL's and RTM's own warnings are theirs, not this project's -Werror's.
target_include_directories(acl_compare SYSTEM PRIVATE "${BONESTREAM_ACL_DIR}/includes" "${BONESTREAM_RTM_DIR}/includes")
target_link_libraries(acl_compare PRIVATE bonestream_tools)
# ACL's asserts stay off (its default without ACL_ON_ASSERT_*), as a game ships it.
