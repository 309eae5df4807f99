# Core engine tests: the safetensors reader, model loading and validation, the network, heap-allocation
# freedom of the real-time path, and parity with the PyTorch reference (tools/reference/make_reference.py).
set(_core_libs nlohmann_json::nlohmann_json Eigen3::Eigen)
h2rat_add_gtest(NAME core_safetensors INTERNAL SOURCES safetensors_test.cpp LABELS unit LIBS ${_core_libs} TIMEOUT 60)
h2rat_add_gtest(NAME core_parity INTERNAL SOURCES parity_test.cpp LABELS parity LIBS ${_core_libs} TIMEOUT 60)
h2rat_add_gtest(NAME core_model SOURCES model_test.cpp LABELS unit LIBS ${_core_libs} TIMEOUT 60)
h2rat_add_gtest(NAME core_network INTERNAL SOURCES network_test.cpp LABELS unit LIBS ${_core_libs} TIMEOUT 60)
h2rat_add_gtest(NAME core_allocations SOURCES alloc_test.cpp LABELS unit LIBS ${_core_libs} TIMEOUT 60)
h2rat_add_gtest(NAME core_kernels INTERNAL SOURCES kernel_test.cpp LABELS unit LIBS ${_core_libs} TIMEOUT 60)
h2rat_add_gtest(NAME core_labels SOURCES labels_test.cpp LABELS unit LIBS ${_core_libs} TIMEOUT 60)
add_test(NAME core_reference_fixtures COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_reference.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_reference_fixtures PROPERTIES LABELS "parity" TIMEOUT 120)
# The same parity and allocation tests on the portable kernel (the default is the CPU's widest: AVX-512 or AVX2).
add_test(NAME core_parity_generic_kernel COMMAND core_parity WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_parity_generic_kernel PROPERTIES LABELS "parity" TIMEOUT 60
                     ENVIRONMENT "H2RAT_NN_KERNEL=generic")
# A model with the optional context and position terms of the attention score, on both kernels.
add_test(NAME core_parity_context COMMAND core_parity WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_parity_context PROPERTIES LABELS "parity" TIMEOUT 60
                     ENVIRONMENT "H2RAT_PARITY_FIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/context")
add_test(NAME core_parity_context_generic_kernel COMMAND core_parity WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_parity_context_generic_kernel PROPERTIES LABELS "parity" TIMEOUT 60
                     ENVIRONMENT "H2RAT_PARITY_FIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/context;H2RAT_NN_KERNEL=generic")
# And on the AVX2 kernel where the CPU would pick AVX-512 (on a CPU without AVX-512 these repeat the default).
add_test(NAME core_parity_avx2_kernel COMMAND core_parity WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_parity_avx2_kernel PROPERTIES LABELS "parity" TIMEOUT 60 ENVIRONMENT "H2RAT_NN_KERNEL=avx2")
add_test(NAME core_parity_context_avx2_kernel COMMAND core_parity WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_parity_context_avx2_kernel PROPERTIES LABELS "parity" TIMEOUT 60
                     ENVIRONMENT "H2RAT_PARITY_FIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/context;H2RAT_NN_KERNEL=avx2")
add_test(NAME core_allocations_avx2_kernel COMMAND core_allocations WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_allocations_avx2_kernel PROPERTIES LABELS "unit" TIMEOUT 60 ENVIRONMENT "H2RAT_NN_KERNEL=avx2")
add_test(NAME core_allocations_generic_kernel COMMAND core_allocations WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(core_allocations_generic_kernel PROPERTIES LABELS "unit" TIMEOUT 60
                     ENVIRONMENT "H2RAT_NN_KERNEL=generic")
