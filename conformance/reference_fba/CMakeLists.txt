# conformance/reference_fba/: the second, deliberately simple FBA encoder (README.md there).
# It depends on the standard library only and on no codec/ source: its streams are an
# independent check of the codec's decoder (conformance/README.md).
add_library(bonestream_reference_fba STATIC ref_arith_encoder.cpp ref_fba_encoder.cpp)
target_include_directories(bonestream_reference_fba PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(bonestream_reference_fba PUBLIC cxx_std_20)
