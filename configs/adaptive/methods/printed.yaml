# The article's law with its printed network and gains (configs/article.yaml).
controller: {kind: tvblf_nn}
