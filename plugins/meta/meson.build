# plugins/meta
