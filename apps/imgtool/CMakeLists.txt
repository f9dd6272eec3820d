molten_app(molten-imgtool SOURCES main.cpp DEPS molten::image)
