# h2rat::Monitor: right frame, no torn frames, bounded memory under a flood, clean shutdown. Uses a test
# encoder (features computed from the pixels, no trunk) so it is fast and runs under ThreadSanitizer
# (-DH2RAT_TSAN=ON) in seconds.
h2rat_add_gtest(NAME monitor_test SOURCES monitor_test.cpp LABELS unit TIMEOUT 120)
