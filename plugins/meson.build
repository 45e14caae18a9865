subdir('vision')
subdir('meta')
subdir('elements')
