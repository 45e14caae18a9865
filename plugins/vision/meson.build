# plugins/vision
