# placeholder: owned by the neighbors work
