# The shipped model (models/h2rat-jaco.safetensors) on a few committed simulator frames and reminders, from PNG
# to answer through the engine's default encoder: catches a change that breaks inference (tokenizer, loader,
# head, trunk backends). Needs the VGG16 trunk (third_party_weights/get-vgg16-trunk.sh), like the parity tests.
h2rat_add_gtest(NAME model_regression SOURCES shipped_model_test.cpp LABELS parity TIMEOUT 300)
