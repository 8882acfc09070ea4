# Time-delay control with its defaults: W_bar from the model (the article's W_bar violates TDC's stability bound on
# this arm), the article's error dynamics (kp = 121, kd = 34).
controller: {kind: tdc}
