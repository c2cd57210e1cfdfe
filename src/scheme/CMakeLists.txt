# placeholder: owned by the scheme work
