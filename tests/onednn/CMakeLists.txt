# oneDNN trunk backend tests: only in builds that have the backend (H2RAT_WITH_ONEDNN).
if(NOT H2RAT_WITH_ONEDNN)
  return()
endif()

# Parity against OpenCV dnn (the reference) on the committed test images; needs the trunk from
# third_party_weights/get-vgg16-trunk.sh (skipped, saying so, without it).
h2rat_add_gtest(NAME onednn_parity_test INTERNAL SOURCES onednn_parity_test.cpp onednn_test_support.cpp
                LABELS parity TIMEOUT 600)
# Our Winograd layer against a direct convolution, layer by layer, every transform kernel: fast.
h2rat_add_gtest(NAME winograd_test INTERNAL SOURCES winograd_test.cpp LABELS unit LIBS h2rat_dnnl)
# Options, precision selection, calibration files and bad trunks: fast.
h2rat_add_gtest(NAME onednn_unit_test INTERNAL SOURCES onednn_unit_test.cpp onednn_test_support.cpp LABELS unit)
# encode() must not allocate: counts every malloc of the process (its own executable, because it replaces
# malloc). Not under sanitizers, which replace malloc themselves.
if(NOT H2RAT_SANITIZE AND NOT H2RAT_TSAN)
  h2rat_add_gtest(NAME onednn_alloc_test INTERNAL SOURCES onednn_alloc_test.cpp onednn_test_support.cpp LABELS parity)
endif()
