# plugins/elements
